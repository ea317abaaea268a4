#include "maskctl/goals/simple_polygon.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>

namespace maskctl::goals {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

bool is_simple_polygon(const std::vector<std::array<double, 2>>& corners) {
  if (corners.size() < 3) return false;
  CGAL::Polygon_2<K> p;
  for (const auto& c : corners) p.push_back(K::Point_2(c[0], c[1]));
  return p.is_simple();
}

}  // namespace maskctl::goals
