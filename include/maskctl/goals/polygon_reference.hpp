#pragma once
// CGAL reference for the distance of a point outside a 2D polygon (tests and benchmarks).
#include <array>
#include <vector>

namespace maskctl::goals {

double cgal_polygon_outside_distance(const std::vector<std::array<double, 2>>& polygon, double x, double z);

}  // namespace maskctl::goals
