#pragma once
// Smooths a grid path into a route (the one place Ceres is called for routes: a swap is one file).
// Least squares over the interior points: curvature (second differences), a fit to the grid path,
// and a hinge on clearance below `min_clearance`, read from a bicubic interpolation of the map.
#include <array>
#include <vector>

#include "maskctl/goals/route_planner.hpp"

namespace maskctl::goals {

struct SmoothingWeights {
  double curvature = 4.0, fit = 0.3, clearance = 20.0;
  double min_clearance = 0.3;  // m
};

// Endpoints stay fixed. Returns the smoothed points (the input when iterations == 0).
std::vector<std::array<double, 2>> smooth_route(const std::vector<std::array<double, 2>>& points, const ClearanceMap& map,
                                                const SmoothingWeights& w, int iterations);

}  // namespace maskctl::goals
