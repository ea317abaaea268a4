#pragma once
// Generation under a goal spec, the whole pipeline in one call (CLI and benchmarks share it): the
// motion the prompt gives without goals (same seed), a planned pelvis route where the spec needs
// one (control/route_objective.hpp), the objectives (control/objectives_for.hpp), and controlled
// generation. Built only with the geometry libraries.
#include <vector>

#include "maskctl/control/controlled_generator.hpp"
#include "maskctl/control/objectives_for.hpp"
#include "maskctl/goals/route_planner.hpp"

namespace maskctl::control {

struct GoalGeneration {
  std::vector<model::GeneratedMotion> plain;  // without goals, same prompts and seed (the route starts and the priors hold to it)
  std::vector<goals::RoutePlan> plans;        // one per request where a route was planned, else empty
  std::vector<ControlledMotion> controlled;
};

// `request` carries the goals, waypoints and body priors; its frames and batch are set here.
// `plan` false: no route even where the spec would take one. `plain`: the unconstrained motions
// of these requests and options, when the caller made them already (they are not made again).
GoalGeneration generate_under_goals(model::Generator& generator, const std::vector<model::GenerateRequest>& reqs,
                                    const model::GenerateOptions& opt, const ControlSchedule& schedule, ObjectiveRequest request,
                                    bool plan = true, const goals::RouteOptions& route = {},
                                    const std::vector<model::GeneratedMotion>* plain = nullptr);

}  // namespace maskctl::control
