#pragma once
// The control-schedule options, the same on `generate` and `eval control`.
#include <CLI/CLI.hpp>

#include <string>

#include "maskctl/control/controlled_generator.hpp"
#include "maskctl/goals/route_planner.hpp"

namespace maskctl::cli {

struct ScheduleOptions {
  std::string name = "fast";
  control::ControlSchedule given;  // the values of the override flags
  bool no_rigid_goals = false;
  bool no_goal_foot_lock = false;
  bool no_regularizer = false;
  bool regularizer_on_routes = false;
  std::string final_solver;  // empty: the schedule's
  std::string fit_round_scaling;  // empty: the schedule's
  std::string regularizer_guidance;  // empty: the schedule's
};

void add_schedule_options(CLI::App* c, ScheduleOptions& s);
// The named schedule with every override flag that was given applied.
control::ControlSchedule resolve_schedule(const CLI::App* c, const ScheduleOptions& s);
// --route-timing even|own-pace and --route-duck-cost, on `generate` and `eval hsi`.
void add_route_options(CLI::App* c, goals::RouteOptions& route);

}  // namespace maskctl::cli
