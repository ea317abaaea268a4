#pragma once
// Goals see a rigid body: the decoder's joints re-boned to fixed lengths (each bone keeps its
// direction, from the pelvis out), so no goal can be met by stretching a bone; only the body
// priors (control/body_prior.hpp) see the raw joints, and hold their bones. Without it the
// optimiser pulled a wrist clear of an obstacle by growing the forearm 35%, which the skeleton
// fit then undid (bench/results/hsi.md: implausible samples).
#include <torch/torch.h>

namespace maskctl::control {

// joints [B, T, 22, 3], lengths [B, 21] (bone of joint k = 1..21 to its SMPL-22 parent) ->
// joints [B, T, 22, 3] with the same pelvis and bone directions and those lengths. Differentiable.
torch::Tensor with_bone_lengths(const torch::Tensor& joints, const torch::Tensor& lengths);

// Each bone's median length over frames, detached: joints [B, T, 22, 3] -> [B, 21].
torch::Tensor median_bone_lengths(const torch::Tensor& joints);

}  // namespace maskctl::control
