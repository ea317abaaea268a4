#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>

#include <cmath>

#include "maskctl/goals/polygon_reference.hpp"

namespace maskctl::goals {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

double cgal_polygon_outside_distance(const std::vector<std::array<double, 2>>& poly, double x, double z) {
  CGAL::Polygon_2<K> P;
  for (const auto& v : poly) P.push_back(K::Point_2(v[0], v[1]));
  K::Point_2 q(x, z);
  if (P.bounded_side(q) != CGAL::ON_UNBOUNDED_SIDE) return 0.0;
  double best = 1e300;
  for (auto e = P.edges_begin(); e != P.edges_end(); ++e) best = std::min(best, CGAL::to_double(CGAL::squared_distance(q, *e)));
  return std::sqrt(best);
}

}  // namespace maskctl::goals
