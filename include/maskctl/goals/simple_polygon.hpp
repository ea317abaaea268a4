#pragma once
// Whether a ground polygon ([x, z] corners, in order) bounds one region: no edge crosses or
// touches another but its neighbours, and no corner repeats. A bow tie has two insides, and
// which one a joint is "in" depends on the test used. CGAL's sweep, O(n log n).
#include <array>
#include <vector>

namespace maskctl::goals {

bool is_simple_polygon(const std::vector<std::array<double, 2>>& corners);

}  // namespace maskctl::goals
