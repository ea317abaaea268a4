#pragma once
// What the control optimiser minimises: any loss of the global joints. Joint targets, every goal
// of a goal spec (control/goal_objective.hpp) and a user's own C++ loss all plug in the same way:
//
//   control::JointObjective keep_head_low{"head below 1.2 m",
//       [](const torch::Tensor& j) { return torch::relu(j.select(2, 15).select(-1, 1) - 1.2).mean(1); },
//       [](const torch::Tensor& j) { return (j.select(2, 15).select(-1, 1) <= 1.2 + 1e-3).all(1); }};
#include <torch/torch.h>

#include <functional>
#include <string>
#include <vector>

#include "maskctl/control/joint_targets.hpp"

namespace maskctl::control {

struct JointObjective {
  std::string name;
  // joints [B, T, 22, 3] (T = the requested length) -> [B], differentiable, >= 0.
  std::function<torch::Tensor(const torch::Tensor& joints)> loss;
  // joints -> [B] bool: the objective is met (the optimiser stops early once all are). Empty:
  // met when the loss is 0, which suits hinge losses.
  std::function<torch::Tensor(const torch::Tensor& joints)> met;
  // joints -> [B] metres for the report (e.g. the largest distance to a target). Empty: the loss.
  std::function<torch::Tensor(const torch::Tensor& joints)> error;
  double weight = 1.0;
  torch::Tensor met_by(const torch::Tensor& joints) const;  // [B] bool
};

// Squared-distance loss at the controlled entries; error = the largest distance to a target; met
// when every controlled entry is within `tolerance_m` metres of its target.
JointObjective joint_control_objective(JointTargets targets, double tolerance_m);

// The weighted sum of the objectives' losses, [B].
torch::Tensor total_loss(const std::vector<JointObjective>& objectives, const torch::Tensor& joints);
// [B] bool: every objective met.
torch::Tensor all_met(const std::vector<JointObjective>& objectives, const torch::Tensor& joints);

}  // namespace maskctl::control
