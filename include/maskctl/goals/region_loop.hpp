#pragma once
// A pelvis route for a motion that must stay in a box (HSI-3's 2 m square, a pen, a stage) and
// has no scene to plan around. A straight walk or run leaves any small box within seconds, and
// gradients that pull each joint back inward only make the feet slide on the spot (controlled
// skating 2-4x the unconstrained motion's on HSI-3). A walk that turns stays a walk: the route
// keeps the unconstrained motion's speed frame by frame, no faster than a body turns at that
// curvature, and bends its path into a loop inside the box (a steered point that follows a
// circle's tangent with bounded curvature, shrunk until it stays inside). Where the
// unconstrained path already stays in, the route is that path.
// Plain data in and out, no libtorch.
#include <array>
#include <vector>

#include "maskctl/goals/route_planner.hpp"

namespace maskctl::goals {

struct RegionLoopOptions {
  double margin = 0.05;         // m the loop keeps from the region's sides
  double step = 0.01;           // m, integration step of the steered point
  double min_radius = 0.15;     // m; a region tighter than this gets no loop
  double gain = 2.0;            // radial correction toward the circle, per radius of error
  double turn_radius_ratio = 0.5;  // tightest turn, x the loop's radius (entry from the centre)
  // Sideways acceleration the body may turn with, m/s^2: a run at 2.4 m/s round a 0.7 m loop
  // would need 8, so the route slows where it bends (v <= sqrt(a / curvature)).
  double lateral_acceleration = 3.0;
  double fps = 20;
};

// `plain_pelvis`: the unconstrained motion's pelvis xz per frame (its start, its speed and its
// turning sense are kept); `region`: where the pelvis must stay for every frame.
RoutePlan plan_region_loop(const std::vector<std::array<double, 2>>& plain_pelvis, const RouteRegion& region,
                           const RegionLoopOptions& opt = {});

}  // namespace maskctl::goals
