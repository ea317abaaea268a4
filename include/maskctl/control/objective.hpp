#pragma once
// What the control optimiser minimises: any loss of the global joints. Joint targets, every goal
// of a goal spec (control/goal_objective.hpp) and a user's own C++ loss all plug in the same way:
//
//   auto keep_head_low = control::loss_objective("head below 1.2 m",
//       [](const torch::Tensor& j) { return torch::relu(j.select(2, 15).select(-1, 1) - 1.2).mean(1); },
//       [](const torch::Tensor& j) { return (j.select(2, 15).select(-1, 1) <= 1.2 + 1e-3).all(1); });
#include <torch/torch.h>

#include <functional>
#include <string>
#include <vector>

#include "maskctl/control/joint_targets.hpp"

namespace maskctl::control {

// One evaluation of an objective on joints [B, T, 22, 3] (T = the requested length).
struct ObjectiveValue {
  torch::Tensor loss;   // [B], differentiable, >= 0
  torch::Tensor met;    // [B] bool: the optimiser stops early once every objective of every row is
  torch::Tensor error;  // [B], metres where the objective defines them (else the loss), for reports
  torch::Tensor worst;  // optional [B]: the largest violation, where `met` compares it and `error` is a mean
  torch::Tensor converged;  // optional [B] bool: precise enough for the optimiser to stop (default: met)
  // optional [B] bool: converged with nothing left to gain, where the joint refinement stops
  // (default: converged at zero loss). A bound's hinge reaches 0 at its solve margin; a distance
  // to a target is positive until exact, so a placing objective is settled once converged.
  torch::Tensor settled;
};

// One call yields loss, met and error together, because the optimiser needs all of them at each
// iteration and a goal computes them from the same distances.
struct JointObjective {
  std::string name;
  std::function<ObjectiveValue(const torch::Tensor& joints)> evaluate;
  // Optional: the same evaluation, handed also `rigid`, rigid_view(joints) (the joints re-boned to
  // their median bone lengths, control/rigid_bones.hpp), by a caller that has it already. Controlled generation builds that view once a pass for the goals;
  // the priors that need it too (accelerations, rigidity) take it instead of re-boning again.
  std::function<ObjectiveValue(const torch::Tensor& joints, const torch::Tensor& rigid)> evaluate_rigid;
  double weight = 1.0;
  // A regulariser (a body prior such as fixed bone lengths, the planned route) adds its loss and
  // keeps the optimiser going while it is not met, but does not decide whether the goals are met;
  // it is reported beside them.
  bool regulariser = false;
  // Called once per generation with the joints [B, T, 22, 3] the optimiser starts from (before its
  // first step), so a prior can hold the motion to what it was rather than to a fixed bound.
  std::function<void(const torch::Tensor& joints)> begin;
  // Optional [B or 1, T, 22] float: the entries this objective pins to a place (joint targets,
  // a head height at given frames). The output's skeleton fit holds them closer than the rest,
  // so fixing the bones does not undo them.
  torch::Tensor pins;
  // Optional: the positions it asks of those joints, position [B or 1, T, 22, 3] and mask
  // [B or 1, T, 22] (all three coordinates given), which the Logits Regularizer takes as its
  // control signal (METHOD.md 4.1). Goals that bound rather than place (obstacles, regions,
  // a height) leave it empty.
  JointTargets targets;
  // The targets are a plan the goal compiler made (a route around a scene), not places the user
  // asked for: the regularizer takes them only under ControlSchedule::regularizer_on_routes.
  bool planned_targets = false;
  // A body prior (control/body_prior.hpp): in the fit rounds it sees the network's raw joints and
  // may weigh more (ControlSchedule::fit_round_body_scale).
  bool body = false;
  // Optional [B] (metres): a sample's body is plausible when its skeleton-fit residual is at most
  // this (the unconstrained motion's + a slack); the fit rounds repair it otherwise.
  torch::Tensor fit_residual_limit;
  // A body prior whose `met`, on the fitted output, is part of what makes a sample plausible (the
  // data's acceleration bound, which `eval hsi` judges by): the fit rounds repair it otherwise.
  bool judges_plausibility = false;
  // A body prior that holds what the plausibility rule judges (bone lengths, rigidity,
  // accelerations): under FitRoundScaling::kPlausibilityPriors only these weigh more in the fit
  // rounds, so the others (skating, ground, self-collision) do not outweigh the goals there.
  bool repairs_body = false;
};

using JointFunction = std::function<torch::Tensor(const torch::Tensor& joints)>;
// An objective from its loss alone. Empty `met`: met when the loss is 0, which suits hinge
// losses; empty `error`: the loss. `met` and `error` run without gradient.
JointObjective loss_objective(std::string name, JointFunction loss, JointFunction met = {}, JointFunction error = {});

// Squared-distance loss at the controlled entries (MaskControl's), plus joint_control_excess
// beyond a quarter of the tolerance when `tolerance_m` > 0; error = the largest distance to a target; met
// when every controlled entry is within `tolerance_m` metres of its target, converged (the early
// stop) within half of it, so the worst entry lands inside the tolerance, not on its edge.
JointObjective joint_control_objective(JointTargets targets, double tolerance_m);

struct CombinedValue {
  torch::Tensor loss;  // [B], the weighted sum of the losses
  torch::Tensor met;   // [B] bool, every objective (regularisers aside) met
  torch::Tensor converged;  // [B] bool, every objective converged (regularisers: met)
  torch::Tensor plausible;  // [B] bool, every objective that judges plausibility met
  torch::Tensor settled;    // [B] bool, every objective settled (evaluate_all only)
};
// `rigid`, where given, is the rigid view of `joints` (see JointObjective::evaluate_rigid).
CombinedValue evaluate_all(const std::vector<JointObjective>& objectives, const torch::Tensor& joints, const torch::Tensor& rigid = {});

}  // namespace maskctl::control
