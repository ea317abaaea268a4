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
      return ObjectiveValue{e.loss, e.pass.detach(), e.error, e.worst, e.converged, e.settled};
    };
    // Goals that put given joints at given places and frames pin them for the skeleton fit; the
    // others (obstacles, regions, ceilings) constrain the whole body and pin nothing.
    const bool pinning = goal.type == goals::GoalType::kWaypoint || goal.type == goals::GoalType::kTrajectory ||
                         goal.type == goals::GoalType::kJointHeight;
    if (pinning && compiled->spec().length > 0) {
      o.pins = torch::zeros({1, compiled->spec().length, 22});
      for (int f : goal.frames)
        for (int jt : goal.joints)
          if (f >= 0 && f < compiled->spec().length) o.pins[0][f][jt] = 1.f;
    }
    // Waypoints and trajectories that give all three coordinates are control targets too.
    const bool placing = goal.type == goals::GoalType::kWaypoint || goal.type == goals::GoalType::kTrajectory;
    if (placing && goal.axes == std::array<bool, 3>{true, true, true} && compiled->spec().length > 0 &&
        goal.targets.size() == goal.frames.size()) {
      const int T = compiled->spec().length;
      o.targets = {torch::zeros({1, T, 22, 3}), torch::zeros({1, T, 22}, torch::kBool)};
      for (size_t i = 0; i < goal.frames.size(); ++i)
        for (int jt : goal.joints)
          if (goal.frames[i] >= 0 && goal.frames[i] < T) {
            o.targets.position[0][goal.frames[i]][jt] = torch::tensor({goal.targets[i][0], goal.targets[i][1], goal.targets[i][2]});
            o.targets.mask[0][goal.frames[i]][jt] = true;
          }
    }
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace maskctl::control
