#pragma once
// Goals see a rigid body: the decoder's joints re-boned to fixed lengths (each bone keeps its
// direction, from the pelvis out), so no goal can be met by stretching a bone; only the body
// priors (control/body_prior.hpp) see the raw joints, and hold their bones. Without it the
// optimiser pulled a wrist clear of an obstacle by growing the forearm 35%, which the skeleton
// fit then undid (bench/results/hsi.md: implausible samples).
#include <torch/torch.h>

namespace maskctl::control {

// Which implementation re-bones. kFused: one autograd node with a plain C++ forward and backward
// (control/rigid_bones_fused.cpp), the default: controlled generation re-bones three times per
// decoder pass (the goal view, the rigidity and the acceleration priors), and as a libtorch graph
// each call is about 170 small ops forward and as many backward. kLibtorch: the reference the
// fused kernel is held to (tests/test_body_prior.cpp, RigidBones.*).
enum class RigidBonesBackend { kFused, kLibtorch };

// joints [B, T, 22, 3], lengths [B, 21] (bone of joint k = 1..21 to its SMPL-22 parent) ->
// joints [B, T, 22, 3] with the same pelvis and bone directions and those lengths. Differentiable
// in both arguments.
torch::Tensor with_bone_lengths(const torch::Tensor& joints, const torch::Tensor& lengths,
                                RigidBonesBackend backend = RigidBonesBackend::kFused);

// Each bone's median length over frames, detached: joints [B, T, 22, 3] -> [B, 21].
torch::Tensor median_bone_lengths(const torch::Tensor& joints);

// The rigid view of a motion: joints re-boned to their own median lengths,
// with_bone_lengths(joints, median_bone_lengths(joints)), what the goals see and what the
// rigidity and acceleration priors measure against.
torch::Tensor rigid_view(const torch::Tensor& joints);

}  // namespace maskctl::control
