#include "maskctl/control/objective.hpp"

#include "maskctl/core/error.hpp"

namespace maskctl::control {

torch::Tensor JointObjective::met_by(const torch::Tensor& joints) const {
  torch::NoGradGuard ng;
  return met ? met(joints) : loss(joints) <= 0;
}

JointObjective joint_control_objective(JointTargets targets, double tolerance_m) {
  if (auto why = targets.Validate(); !why.empty()) throw Error(why);
  JointObjective o;
  o.name = "joint targets";
  o.loss = [targets](const torch::Tensor& j) { return joint_control_loss(j, targets); };
  o.met = [targets, tolerance_m](const torch::Tensor& j) { return joint_control_error(j, targets).max <= tolerance_m; };
  o.error = [targets](const torch::Tensor& j) { return joint_control_error(j, targets).max; };
  return o;
}

torch::Tensor total_loss(const std::vector<JointObjective>& objectives, const torch::Tensor& joints) {
  torch::Tensor sum = torch::zeros({joints.size(0)}, joints.options());
  for (const auto& o : objectives) sum = sum + o.weight * o.loss(joints);
  return sum;
}

torch::Tensor all_met(const std::vector<JointObjective>& objectives, const torch::Tensor& joints) {
  torch::Tensor ok = torch::ones({joints.size(0)}, torch::kBool);
  for (const auto& o : objectives) ok = ok & o.met_by(joints);
  return ok;
}

}  // namespace maskctl::control
