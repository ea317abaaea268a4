#include "maskctl/control/goal_objective.hpp"

namespace maskctl::control {

std::vector<JointObjective> goal_objectives(std::shared_ptr<const goals::CompiledGoals> compiled) {
  std::vector<JointObjective> out;
  for (const auto& goal : compiled->spec().goals) {
    const goals::Goal* g = &goal;  // lives as long as `compiled`, which every lambda holds
    JointObjective o;
    o.name = goal.name.empty() ? goals::type_name(goal.type) : goal.name;
    o.weight = goal.weight;
    o.evaluate = [compiled, g](const torch::Tensor& j) {
      goals::GoalEval e = compiled->evaluate_one(*g, j);
      return ObjectiveValue{e.loss, e.pass.detach(), e.error, e.worst, e.converged};
    };
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace maskctl::control
