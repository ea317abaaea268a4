#pragma once
// The last centimetre to a placed target, handed to the skeleton fit. The fit is an
// inverse-kinematics solve with fixed bones; given a target itself (at the pins' weight) it closes
// the gap the decoder left, where the decoder alone stopped at 0.7-2 cm on dense targets.
#include <torch/torch.h>

#include "maskctl/control/joint_targets.hpp"

namespace maskctl::control {

// joints [B, F, 22, 3]; every entry of `targets` within `radius_m` of its joint becomes the target
// itself, and that displacement is spread over the joint's neighbouring frames, fading linearly to
// nothing `spread_frames` + 1 frames away (motion warping, Witkin and Popovic 1995), so no frame
// pops alone. Between two snapped frames the displacement blends from one to the other: a frame f
// between keys a and b with triangle weights wa, wb moves by max(wa, wb) (wa da + wb db) / (wa + wb).
// Entries farther than the radius, and joints with no snapped entry, stay. Not differentiable.
torch::Tensor snap_to_targets(const torch::Tensor& joints, const JointTargets& targets, double radius_m, int spread_frames);

}  // namespace maskctl::control
