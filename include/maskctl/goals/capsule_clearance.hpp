#pragma once
// How far the body's capsules stay clear of a scene's obstacles: five points along each of 21
// bones (capsule_points) looked up in the obstacle SDF, with the gradient
// that escapes toward the frame's pelvis (sdf_lookup_escaping_toward), less each capsule's radius.
// An obstacle goal with `capsules: true` runs it on every control pass: over a 196-frame motion,
// 20,580 lookups, where the libtorch graph around the lookup (points, escape, radii and their
// backward) cost twice the lookup itself (bench_control, BM_PassObjectives; BM_CapsuleClearance).
// Every backend computes the same function and gradient (tests Goals.CapsuleClearance*).
#include <torch/torch.h>

#include "maskctl/scene/signed_distance_grid.hpp"

namespace maskctl::goals {

// Capsule sample points along the body's bones [B, F, S, 3] and their radii [S].
std::pair<torch::Tensor, torch::Tensor> capsule_points(const torch::Tensor& joints);

enum class CapsuleClearanceBackend {
  kFused,     // one pass over frames: points, lookups and the escape in place; backward scatters to the bone ends
  kLibtorch,  // capsule_points + sdf_lookup_escaping_toward - radius, as libtorch ops (the reference)
};

// joints [B, F, 22, 3] (float or double) -> [B, F, S] (S = capsule samples): signed distance of
// each capsule sample's surface to the obstacles (< 0: inside), differentiable in the joints (the
// pelvis anchors of the escape are not). `outside_count` (if given): lookups outside the grid.
torch::Tensor capsule_clearance(const scene::SignedDistanceGrid& grid, const torch::Tensor& joints, int64_t* outside_count = nullptr,
                                CapsuleClearanceBackend backend = CapsuleClearanceBackend::kFused);

}  // namespace maskctl::goals
