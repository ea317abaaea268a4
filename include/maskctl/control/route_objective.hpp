#pragma once
// The route of the goal compiler's planner (goals/route_planner.hpp) as a control objective, and
// the decision of when a goal spec needs one. Built only with the geometry libraries.
#include <nlohmann/json.hpp>
#include <vector>

#include "maskctl/control/objective.hpp"
#include "maskctl/goals/objectives.hpp"
#include "maskctl/goals/route_planner.hpp"
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::control {

// Pelvis xz within `band` metres of its planned position at every frame; routes [B][frames] xz.
// A regulariser: it steers the motion, the goals decide pass/fail.
JointObjective route_objective(const std::vector<std::vector<std::array<double, 2>>>& routes, double band = 0.1);

// The routes as pelvis targets on every frame, for the Logits Regularizer's signal
// (JointObjective::targets): x and z from the route, y the pelvis height of `plain[b]` (the motion
// the route was planned from) at that frame.
JointTargets route_targets(const std::vector<std::vector<std::array<double, 2>>>& routes, const std::vector<JointPositions>& plain);

// A spec needs a route when it has a scene and an obstacle or ceiling goal, or no scene and a
// region that holds the pelvis over every frame (and no pelvis waypoints); never when it has a
// pelvis trajectory of its own (which is a route already).
bool needs_route(const goals::GoalSpec& spec);

// Plans from the pelvis of `plain` (the motion the generator makes for the prompt without goals)
// at frame 0, through the spec's pelvis waypoints in frame order, to its last one, or to where
// `plain` ends when there is none; box regions that hold the pelvis bound it (over every frame, or
// over some frames when the start and every stop lie inside). Without a scene: a loop inside the
// whole-motion region at `plain`'s speed (goals/region_loop.hpp).
goals::RoutePlan plan_for_goals(const goals::CompiledGoals& goals, const JointPositions& plain, const goals::RouteOptions& opt = {});

// The plan for the JSON report: found or why not, length, clearance, and the pelvis xz per frame.
nlohmann::json route_json(const goals::RoutePlan& plan);

}  // namespace maskctl::control
