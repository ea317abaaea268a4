#pragma once
// Joint control targets (METHOD.md 4.1): global joint positions and an explicit mask, so a target
// at the origin is a real target and an unmasked entry is free whatever its value.
#include <torch/torch.h>

#include <array>
#include <string>
#include <vector>

namespace maskctl::control {

struct JointTargets {
  torch::Tensor position;  // [B, T, 22, 3] float, metres, y up
  torch::Tensor mask;      // [B, T, 22] bool: true = controlled
  std::string Validate() const;  // "" when fine
  int64_t frames() const { return position.size(1); }
};

// One target of one joint at one frame, as `--waypoint JOINT:FRAME:X,Y,Z` gives it.
struct Waypoint {
  int joint = 0;
  int frame = 0;
  std::array<float, 3> xyz{};
};

// "JOINT:FRAME:X,Y,Z": JOINT by SMPL-22 name (pelvis, head, left_wrist, ...) or index 0..21,
// FRAME an index at 20 fps, X,Y,Z in metres. An error quotes the text and says what is wrong.
Waypoint parse_waypoint(const std::string& text);

// Targets for one motion of `frames` frames (B = 1). A frame past the motion is an error.
JointTargets targets_from_waypoints(const std::vector<Waypoint>& waypoints, int frames);

// Per sample: mean over controlled (frame, joint) entries of the squared distance (m^2), 0 for a
// sample with no controlled entry. joints [B, T', 22, 3] with T' >= T; frames past T are free.
torch::Tensor joint_control_loss(const torch::Tensor& joints, const JointTargets& targets);

// Per sample: mean + largest distance beyond `margin_m` over controlled entries (metres, 0 when
// every entry is within the margin). The mean square above lets the worst of many dense targets
// stay past the tolerance while the rest are met; this term makes it drive the optimiser.
torch::Tensor joint_control_excess(const torch::Tensor& joints, const JointTargets& targets, double margin_m);

// Per sample, metres, detached: mean and largest distance over controlled entries (0 when none).
struct JointControlError {
  torch::Tensor mean, max;  // [B]
};
JointControlError joint_control_error(const torch::Tensor& joints, const JointTargets& targets);

}  // namespace maskctl::control
