#include <gtest/gtest.h>

#include <cmath>

#include "maskctl/goals/route_planner.hpp"
#include "test_util.hpp"

using namespace maskctl;
using namespace maskctl::goals;

namespace {

// A floor and a wall across z = 2 from x = -3 to 3, with a 1.2 m gap at x in [0.9, 2.1] unless
// `closed`; `ring` adds walls all around the start instead.
std::shared_ptr<const scene::BakedScene> wall_scene(bool gap, bool ring = false) {
  std::string y = "voxel: 0.04\nobjects:\n  - name: floor\n    plane: {size: [10, 10]}\n";
  auto wall = [&](double cx, double cz, double sx, double sz) {
    y += "  - name: wall\n    box: {size: [" + std::to_string(sx) + ", 2.0, " + std::to_string(sz) + "]}\n    translate: [" +
         std::to_string(cx) + ", 1.0, " + std::to_string(cz) + "]\n";
  };
  if (ring) {
    wall(0, 1.5, 3.2, 0.2), wall(0, -1.5, 3.2, 0.2), wall(1.5, 0, 0.2, 3.2), wall(-1.5, 0, 0.2, 3.2);
  } else if (gap) {
    wall(-1.05, 2.0, 3.9, 0.2), wall(2.55, 2.0, 0.9, 0.2);  // x in [-3, 0.9] and [2.1, 3]
  }
  auto dir = test::temp_dir("route");
  return scene::bake_scene(scene::parse_scene(y, dir / "s.yaml"), 1);
}

double curvature(const std::vector<std::array<double, 2>>& p) {
  double c = 0;
  for (size_t i = 1; i + 1 < p.size(); ++i)
    for (int a = 0; a < 2; ++a) c += std::pow(p[i - 1][size_t(a)] - 2 * p[i][size_t(a)] + p[i + 1][size_t(a)], 2);
  return c;
}

}  // namespace

TEST(RoutePlanner, GoesThroughTheGapAndArrivesOnTime) {
  auto s = wall_scene(true);
  RoutePlan p = plan_route(*s, {0, 0}, {{99, {0, 4}}}, 120, {});
  ASSERT_TRUE(p.found) << p.why;
  // It crosses the wall's line inside the gap, at least a body radius from its sides.
  bool crossed = false;
  for (size_t i = 1; i < p.polyline.size(); ++i)
    if ((p.polyline[i - 1][1] - 2.0) * (p.polyline[i][1] - 2.0) <= 0) {
      crossed = true;
      EXPECT_GT(p.polyline[i][0], 0.9 + 0.2);
      EXPECT_LT(p.polyline[i][0], 2.1 - 0.2);
    }
  EXPECT_TRUE(crossed);
  EXPECT_GE(p.min_clearance, RouteOptions{}.body_radius);
  // Longer than the straight 4 m (the detour), shorter than going round the wall's far end.
  EXPECT_GT(p.length, 4.3);
  EXPECT_LT(p.length, 7.0);
  ASSERT_EQ(p.pelvis.size(), 120u);
  EXPECT_NEAR(p.pelvis[0][0], 0, 1e-9);
  EXPECT_NEAR(p.pelvis[99][1], 4, 1e-6);  // at the stop at its frame, and held after it
  EXPECT_NEAR(p.pelvis[119][1], 4, 1e-6);
  // Timed at constant speed along the route: equal steps between frames (+-20% at the bends).
  const double step = p.length / 99;
  for (int f = 1; f < 99; ++f)
    EXPECT_NEAR(std::hypot(p.pelvis[size_t(f)][0] - p.pelvis[size_t(f - 1)][0], p.pelvis[size_t(f)][1] - p.pelvis[size_t(f - 1)][1]), step, 0.2 * step);
}

TEST(RoutePlanner, SmoothingLowersCurvatureAndKeepsClearance) {
  auto s = wall_scene(true);
  RouteOptions raw;
  raw.smoothing_iterations = 0;
  RoutePlan a = plan_route(*s, {0, 0}, {{99, {0, 4}}}, 100, {}, raw), b = plan_route(*s, {0, 0}, {{99, {0, 4}}}, 100, {});
  ASSERT_TRUE(a.found && b.found);
  EXPECT_LT(curvature(b.polyline), 0.5 * curvature(a.polyline));
  EXPECT_GE(b.min_clearance, RouteOptions{}.body_radius);
}

TEST(RoutePlanner, NoRouteSaysWhere) {
  auto s = wall_scene(false, true);
  RoutePlan p = plan_route(*s, {0, 0}, {{50, {0, 4}}}, 60, {});
  EXPECT_FALSE(p.found);
  EXPECT_NE(p.why.find("no route to stop (0, 4) at frame 50"), std::string::npos) << p.why;
}

TEST(RoutePlanner, RegionsBoundTheRoute) {
  // Without walls the straight line is the route; a region x >= 0.5 pushes it aside.
  auto s = wall_scene(false);
  RouteRegion right;
  right.min = {0.5, -1e30};
  RoutePlan p = plan_route(*s, {1, 0}, {{50, {1, 4}}}, 60, {right});
  ASSERT_TRUE(p.found) << p.why;
  for (const auto& q : p.polyline) EXPECT_GE(q[0], 0.5 - 1e-6);
}
