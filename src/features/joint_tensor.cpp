#include "maskctl/features/joint_tensor.hpp"

#include <cstring>

#include "maskctl/core/error.hpp"

namespace maskctl::features {

JointPositions joints_from_tensor(const torch::Tensor& j, float fps) {
  if (j.dim() != 3 || j.size(2) != 3)
    throw Error("joints_from_tensor: expected a [T, J, 3] tensor, got " + std::to_string(j.dim()) + " dimensions");
  torch::Tensor c = j.to(torch::kFloat32).contiguous();
  auto out = JointPositions::zeros(int(c.size(0)), int(c.size(1)), fps);
  if (!out.xyz.empty()) std::memcpy(out.xyz.data(), c.data_ptr<float>(), out.xyz.size() * sizeof(float));
  return out;
}

torch::Tensor joints_to_tensor(const JointPositions& j) {
  return torch::from_blob(const_cast<float*>(j.xyz.data()), {j.frames, j.joints, 3}, torch::kFloat32).clone();
}

}  // namespace maskctl::features
