#pragma once
// Every goal of a compiled goal spec (goals/objectives.hpp) as a control objective: its loss, its
// error in metres and its pass/fail, unchanged. Built only with the geometry libraries.
#include <memory>
#include <vector>

#include "maskctl/control/objective.hpp"
#include "maskctl/goals/objectives.hpp"

namespace maskctl::control {

std::vector<JointObjective> goal_objectives(std::shared_ptr<const goals::CompiledGoals> compiled);

}  // namespace maskctl::control
