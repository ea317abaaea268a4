#include "maskctl/control/rigid_bones.hpp"

#include <vector>

#include "maskctl/control/body_prior.hpp"
#include "maskctl/core/error.hpp"
#include "rigid_bones_fused.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::control {

namespace {

torch::Tensor with_bone_lengths_libtorch(const torch::Tensor& joints, const torch::Tensor& lengths) {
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

}  // namespace

torch::Tensor with_bone_lengths(const torch::Tensor& joints, const torch::Tensor& lengths, RigidBonesBackend backend) {
  if (joints.dim() != 4 || joints.size(2) != smpl22::kJoints || joints.size(3) != 3)
    throw Error("with_bone_lengths: joints [B, T, 22, 3] expected");
  if (lengths.dim() != 2 || lengths.size(0) != joints.size(0) || lengths.size(1) != smpl22::kJoints - 1)
    throw Error("with_bone_lengths: lengths [B, 21] expected");
  if (backend == RigidBonesBackend::kFused && joints.device().is_cpu() && lengths.device().is_cpu())
    return detail::with_bone_lengths_fused(joints, lengths);
  return with_bone_lengths_libtorch(joints, lengths);
}

torch::Tensor median_bone_lengths(const torch::Tensor& joints) {
  return std::get<0>(bone_lengths(joints.detach()).median(1));
}

torch::Tensor rigid_view(const torch::Tensor& joints) { return with_bone_lengths(joints, median_bone_lengths(joints)); }

}  // namespace maskctl::control
