#include "maskctl/control/rigid_bones.hpp"

#include <vector>

#include "maskctl/control/body_prior.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::control {

torch::Tensor with_bone_lengths(const torch::Tensor& joints, const torch::Tensor& lengths) {
  const int64_t B = joints.size(0);
  std::vector<torch::Tensor> out(smpl22::kJoints);
  out[0] = joints.select(2, 0);
  for (int k = 1; k < smpl22::kJoints; ++k) {
    const int p = smpl22::kParents[size_t(k)];  // parents come before their children
    torch::Tensor d = joints.select(2, k) - joints.select(2, p);
    torch::Tensor unit = d / torch::sqrt((d * d).sum(-1, true) + 1e-12);
    out[size_t(k)] = out[size_t(p)] + lengths.select(1, k - 1).view({B, 1, 1}) * unit;
  }
  return torch::stack(out, 2);
}

torch::Tensor median_bone_lengths(const torch::Tensor& joints) {
  return std::get<0>(bone_lengths(joints.detach()).median(1));
}

}  // namespace maskctl::control
