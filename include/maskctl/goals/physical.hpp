#pragma once
// The physical goal types (docs/goals.md): foot skating, self-collision, speed and acceleration
// limits, as signed violations of joints [B, F, J, 3] (> 0 violates) that goals/objectives.cpp
// turns into losses and reports. The same quantities on plain data are eval::foot_skating_ratio,
// skeleton::max_self_penetration and eval::max_acceleration; tests/test_physical_goals.cpp holds
// these to them and to hand computations.
#include <torch/torch.h>

#include "maskctl/goals/physical_limits.hpp"

namespace maskctl::goals::physical {

// Closest distance between segments [p1, q1] and [p2, q2], batched over the leading dimensions
// (the same algorithm as skeleton::segment_distance, differentiable).
torch::Tensor segment_distance(const torch::Tensor& p1, const torch::Tensor& q1, const torch::Tensor& p2, const torch::Tensor& q2);

// Which implementation measures self-penetration. kFused: one autograd node, a plain C++ forward
// (Ericson's closest points, as segment_distance) and backward (the distance's gradient at its
// closest points, where the derivatives through s and t vanish), physical_fused.cpp; the default,
// since controlled generation runs it at every decoder pass over about 80 pairs per frame, about
// 40 small libtorch ops each way. kLibtorch: segment_distance's graph, the reference the fused
// kernel is held to (tests/test_physical_goals.cpp).
enum class SelfPenetrationBackend { kFused, kLibtorch };

// r_a + r_b + margin - distance for every checked capsule pair (skeleton/self_collision.hpp) of
// full bodies [B, F, 22, 3]: [B, F, pairs]. Differentiable in the joints.
torch::Tensor self_penetration(const torch::Tensor& joints, double margin = 0.0,
                               SelfPenetrationBackend backend = SelfPenetrationBackend::kFused);

// Steps between consecutive entries of `frames` (sorted): 1 where frames[i + 1] = frames[i] + 1.
torch::Tensor consecutive_steps(const std::vector<int>& frames);

// Foot skating of points [B, F, J, 3] per step [B, F - 1, J]: a step violates when the point
// moves faster than `max_speed` horizontally (m/s) while below `contact_height` above the floor in
// both frames (`height` [B, F, J], above the floor). The violation is the smaller of the two
// excesses, speed - max_speed and (contact_height - the higher of the two heights) x fps, so it is
// > 0 exactly where eval::foot_skating_ratio's rule sees a skating step (without its smoothing)
// and the optimiser may fix it either way: slow the foot or lift it.
torch::Tensor foot_skating_violation(const torch::Tensor& points, const torch::Tensor& height, double max_speed, double contact_height,
                                     double fps = kMotionFps);

// Speed (m/s) above `max_speed`: [B, F - 1, J].
torch::Tensor speed_violation(const torch::Tensor& points, double max_speed, double fps = kMotionFps);

// Acceleration magnitude (m/s^2) above `max_acceleration`: [B, F - 2, J].
torch::Tensor acceleration_violation(const torch::Tensor& points, double max_acceleration, double fps = kMotionFps);

}  // namespace maskctl::goals::physical
