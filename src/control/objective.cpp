#include "maskctl/control/objective.hpp"

#include "maskctl/core/error.hpp"

namespace maskctl::control {

JointObjective loss_objective(std::string name, JointFunction loss, JointFunction met, JointFunction error) {
  if (!loss) throw Error("objective '" + name + "': no loss function");
  JointObjective o;
  o.name = std::move(name);
  o.evaluate = [loss = std::move(loss), met = std::move(met), error = std::move(error)](const torch::Tensor& j) {
    ObjectiveValue v;
    v.loss = loss(j);
    torch::NoGradGuard ng;
    v.met = met ? met(j) : v.loss.detach() <= 0;
    v.error = error ? error(j) : v.loss.detach();
    return v;
  };
  return o;
}

JointObjective joint_control_objective(JointTargets targets, double tolerance_m) {
  if (auto why = targets.Validate(); !why.empty()) throw Error(why);
  JointObjective o;
  o.name = "joint targets";
  o.pins = targets.mask.to(torch::kFloat);
  o.targets = targets;
  o.evaluate = [targets = std::move(targets), tolerance_m](const torch::Tensor& j) {
    ObjectiveValue v;
    v.loss = joint_control_loss(j, targets);
    // A quarter of the tolerance: the worst entry is pushed to well inside it, not to its edge
    // (val: a margin of half the tolerance stopped sparse targets at 0.4 cm instead of 0.2).
    if (tolerance_m > 0) v.loss = v.loss + joint_control_excess(j, targets, 0.25 * tolerance_m);
    torch::NoGradGuard ng;
    v.error = joint_control_error(j, targets).max;
    v.met = v.error <= tolerance_m;
    v.converged = v.error <= 0.5 * tolerance_m;
    v.settled = v.converged;  // a squared distance: positive until exact
    return v;
  };
  return o;
}

CombinedValue evaluate_all(const std::vector<JointObjective>& objectives, const torch::Tensor& joints, const torch::Tensor& rigid) {
  CombinedValue c{torch::zeros({joints.size(0)}, joints.options()), torch::ones({joints.size(0)}, torch::kBool),
                  torch::ones({joints.size(0)}, torch::kBool), torch::ones({joints.size(0)}, torch::kBool),
                  torch::ones({joints.size(0)}, torch::kBool)};
  for (const auto& o : objectives) {
    ObjectiveValue v = rigid.defined() && o.evaluate_rigid ? o.evaluate_rigid(joints, rigid) : o.evaluate(joints);
    c.loss = c.loss + o.weight * v.loss;
    // A regulariser does not decide whether the goals are met, but the optimiser does not stop
    // while one is violated (a body prior broken on the way to a goal must be repaired first).
    const torch::Tensor converged = v.converged.defined() ? v.converged : v.met;
    c.converged = c.converged & converged;
    c.settled = c.settled & (v.settled.defined() ? v.settled : converged & (v.loss.detach() <= 0));
    if (!o.regulariser) c.met = c.met & v.met;
    if (o.judges_plausibility) c.plausible = c.plausible & v.met;
  }
  return c;
}

}  // namespace maskctl::control
