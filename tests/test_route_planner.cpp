#include <gtest/gtest.h>

#include <cmath>

#include "maskctl/goals/region_loop.hpp"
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

TEST(RoutePlanner, OwnPaceArrivesWhenThePromptsWalkGetsThereAndHolds) {
  // No walls: the route is the straight 4 m from (0, 0) to (0, 4). The prompt walks 0.08 m a frame
  // (1.6 m/s at 20 fps): it covers 4 m by frame 50, half of the 99 frames even timing spreads it over.
  auto s = wall_scene(false);
  RouteOptions own;
  own.timing = RouteTiming::kOwnPace;
  const std::vector<double> pace(120, 0.08);
  RoutePlan p = plan_route(*s, {0, 0}, {{99, {0, 4}}}, 120, {}, own, pace);
  ASSERT_TRUE(p.found) << p.why;
  EXPECT_NEAR(p.length, 4.0, 0.02);
  for (int f : {10, 25, 40}) EXPECT_NEAR(p.pelvis[size_t(f)][1], 0.08 * f, 0.02) << f;
  for (int f : {50, 70, 99, 119}) EXPECT_NEAR(p.pelvis[size_t(f)][1], 4.0, 1e-6) << f;
  // Even timing, the default, takes every frame up to the stop: 4 m x 25 / 99 at frame 25.
  RoutePlan e = plan_route(*s, {0, 0}, {{99, {0, 4}}}, 120, {});
  EXPECT_NEAR(e.pelvis[25][1], 4.0 * 25 / 99, 0.02);
  // A pace too slow for the stop is scaled to reach it on its frame: 0.01 m a frame, then 0.02,
  // covers only 1.79 m by frame 99, so every step grows by 4 / 1.79 and the slow start stays slower.
  std::vector<double> slow(120, 0.02);
  for (int f = 0; f < 20; ++f) slow[size_t(f)] = 0.01;
  RoutePlan w = plan_route(*s, {0, 0}, {{99, {0, 4}}}, 120, {}, own, slow);
  const double walked = 19 * 0.01 + 80 * 0.02, scale = 4.0 / walked;
  EXPECT_NEAR(w.pelvis[19][1], 19 * 0.01 * scale, 0.02);
  EXPECT_NEAR(w.pelvis[60][1], (19 * 0.01 + 41 * 0.02) * scale, 0.02);
  EXPECT_NEAR(w.pelvis[99][1], 4.0, 1e-6);
  // A stop before the last one is reached on its own frame even when the pace would be early:
  // (0, 2) at frame 60, then (0, 4) at frame 99 (the last leg arrives at frame 60 + 2 / 0.08 = 85).
  RoutePlan m = plan_route(*s, {0, 0}, {{60, {0, 2}}, {99, {0, 4}}}, 120, {}, own, pace);
  EXPECT_NEAR(m.pelvis[30][1], 1.0, 0.02);
  EXPECT_NEAR(m.pelvis[60][1], 2.0, 1e-6);
  EXPECT_NEAR(m.pelvis[70][1], 2.8, 0.02);
  EXPECT_NEAR(m.pelvis[85][1], 4.0, 0.02);
  EXPECT_NEAR(m.pelvis[90][1], 4.0, 1e-6);
}

namespace {

// A pelvis at `speed` m/frame from the origin along +z, turning by `turn` rad per frame.
std::vector<std::array<double, 2>> walk(int frames, double speed, double turn) {
  std::vector<std::array<double, 2>> p{{0, 0}};
  double heading = 0;  // from +z toward +x (left of a body facing +z)
  for (int f = 1; f < frames; ++f) {
    heading += turn;
    p.push_back({p.back()[0] + speed * std::sin(heading), p.back()[1] + speed * std::cos(heading)});
  }
  return p;
}

double step_length(const std::vector<std::array<double, 2>>& p, size_t f) {
  return std::hypot(p[f][0] - p[f - 1][0], p[f][1] - p[f - 1][1]);
}

}  // namespace

// HSI-3's square with the pelvis inset by a body radius: a 9.8 s run at 2.4 m/s (23.5 m).
TEST(RegionLoop, ARunStaysInTheBoxNoFasterThanItRunsOrABodyTurns) {
  const RouteRegion box{{-0.78, -0.78}, {0.78, 0.78}};
  const auto plain = walk(196, 0.12, 0.0);
  RoutePlan p = plan_region_loop(plain, box);
  ASSERT_TRUE(p.found) << p.why;
  ASSERT_EQ(p.pelvis.size(), plain.size());
  for (const auto& q : p.pelvis) {
    EXPECT_LE(std::abs(q[0]), 0.78 - 0.05 + 1e-9);
    EXPECT_LE(std::abs(q[1]), 0.78 - 0.05 + 1e-9);
  }
  EXPECT_GE(p.min_clearance, 0.05 - 1e-9);
  // No frame covers more than the unconstrained motion's, and the body turns no harder than
  // 3 m/s^2 sideways (|v x a| / |v| by central differences at 20 fps): at 2.4 m/s round the loop
  // that would be 8.
  for (size_t f = 1; f < p.pelvis.size(); ++f) EXPECT_LE(step_length(p.pelvis, f), 0.12 + 1e-9) << f;
  double worst = 0;
  for (size_t f = 1; f + 1 < p.pelvis.size(); ++f) {
    const std::array<double, 2> v{(p.pelvis[f + 1][0] - p.pelvis[f - 1][0]) * 10, (p.pelvis[f + 1][1] - p.pelvis[f - 1][1]) * 10},
        a{(p.pelvis[f + 1][0] - 2 * p.pelvis[f][0] + p.pelvis[f - 1][0]) * 400, (p.pelvis[f + 1][1] - 2 * p.pelvis[f][1] + p.pelvis[f - 1][1]) * 400};
    worst = std::max(worst, std::abs(v[0] * a[1] - v[1] * a[0]) / std::max(1e-9, std::hypot(v[0], v[1])));
  }
  EXPECT_LE(worst, 3.0 * 1.1);
  EXPECT_GT(worst, 2.0);  // and it does turn about that hard: the cap is what sets the pace
  // Round a loop of radius r <= 0.73 m at sqrt(3 r) <= 1.48 m/s for 9.75 s: at most 14.4 m.
  EXPECT_GT(p.length, 8.0);
  EXPECT_LT(p.length, 14.5);
}

TEST(RegionLoop, TurnsTheWayTheUnconstrainedMotionTurnsWithBoundedCurvature) {
  const RouteRegion box{{-1, -1}, {1, 1}};
  for (double turn : {0.01, -0.01}) {
    RoutePlan p = plan_region_loop(walk(150, 0.06, turn), box);
    ASSERT_TRUE(p.found) << p.why;
    double signed_turn = 0, max_curvature = 0;
    for (size_t f = 2; f < p.pelvis.size(); ++f) {
      std::array<double, 2> a{p.pelvis[f - 1][0] - p.pelvis[f - 2][0], p.pelvis[f - 1][1] - p.pelvis[f - 2][1]},
          b{p.pelvis[f][0] - p.pelvis[f - 1][0], p.pelvis[f][1] - p.pelvis[f - 1][1]};
      const double angle = std::atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]);
      signed_turn += angle;
      max_curvature = std::max(max_curvature, std::abs(angle) / 0.06);
    }
    // walk() turns toward +x, which is clockwise in (x, z), so cross(a, b) < 0 for turn > 0.
    EXPECT_EQ(signed_turn < 0, turn > 0) << signed_turn;
    // The loop's radius is at most 0.95 m; the tightest turn half of it, never under 0.15 / 2.
    EXPECT_LE(max_curvature, 1.0 / (0.5 * 0.15) + 1e-6);
    EXPECT_GT(std::abs(signed_turn), 2 * M_PI);  // 8.9 m (1.2 m/s: slowed only on the entry) round a loop of at most 6 m
  }
}

TEST(RegionLoop, KeepsAPathThatStaysInAndSaysWhyWhenThereIsNoLoop) {
  const auto plain = walk(60, 0.01, 0.0);  // 0.59 m
  RoutePlan same = plan_region_loop(plain, {{-1, -1}, {1, 1}});
  ASSERT_TRUE(same.found);
  EXPECT_EQ(same.pelvis, plain);
  RoutePlan outside = plan_region_loop(walk(60, 0.1, 0.0), {{0.5, 0.5}, {1, 1}});
  EXPECT_FALSE(outside.found);
  EXPECT_NE(outside.why.find("outside the region"), std::string::npos) << outside.why;
  RoutePlan tight = plan_region_loop(walk(60, 0.1, 0.0), {{-0.1, -0.1}, {0.1, 0.1}});
  EXPECT_FALSE(tight.found);
  EXPECT_NE(tight.why.find("no loop"), std::string::npos) << tight.why;
}

namespace {

// A floor and a beam across the way at z = 2 (underside at 1.2 m, 0.3 m deep), `width` long,
// centred on x = 0, on two posts at its ends that the legs cannot pass.
std::shared_ptr<const scene::BakedScene> beam_scene(double width) {
  const std::string w = std::to_string(width), post_x = std::to_string(width / 2 + 0.1);
  const std::string y = "voxel: 0.04\nobjects:\n  - name: floor\n    plane: {size: [12, 12]}\n"
                        "  - name: beam\n    box: {size: [" + w + ", 0.2, 0.3]}\n    translate: [0, 1.3, 2.0]\n"
                        "  - name: post\n    box: {size: [0.2, 1.4, 0.3]}\n    translate: [" + post_x + ", 0.7, 2.0]\n"
                        "  - name: post\n    box: {size: [0.2, 1.4, 0.3]}\n    translate: [-" + post_x + ", 0.7, 2.0]\n";
  auto dir = test::temp_dir("route_beam");
  return scene::bake_scene(scene::parse_scene(y, dir / "s.yaml"), 1);
}

}  // namespace

// Ducking costs duck_cost extra per metre ducked; the strip where the head band is blocked under
// a 0.3 m deep beam is at most 0.3 + 2 x 0.6 x body radius = 0.56 m deep, so ducking costs at most
// 1.7 m at the default 3. Round the post of a 3 m beam is 2 x hypot(1.7 + 0.45, 2) - 4, about
// 1.9 m further: the route ducks. Round a 0.4 m beam's post is a few tens of centimetres: it walks
// round. At 30 ducking costs several metres more than the detour round the 3 m beam.
TEST(RoutePlanner, DucksUnderABeamAcrossTheWayAndWalksRoundAShortOne) {
  const RouteOptions opt;
  ASSERT_DOUBLE_EQ(opt.duck_cost, 3.0);  // the hand computation above
  RoutePlan wide = plan_route(*beam_scene(3.0), {0, 0}, {{99, {0, 4}}}, 120, {}, opt);
  ASSERT_TRUE(wide.found) << wide.why;
  EXPECT_GT(wide.ducking_cells, 0);
  EXPECT_LT(wide.length, 4.3);  // straight under it
  RoutePlan narrow = plan_route(*beam_scene(0.4), {0, 0}, {{99, {0, 4}}}, 120, {}, opt);
  ASSERT_TRUE(narrow.found) << narrow.why;
  EXPECT_EQ(narrow.ducking_cells, 0);
  EXPECT_GT(narrow.length, 4.05);
  // The old cost sent the body round the 3 m beam's post.
  RouteOptions old = opt;
  old.duck_cost = 30;
  RoutePlan round = plan_route(*beam_scene(3.0), {0, 0}, {{99, {0, 4}}}, 120, {}, old);
  ASSERT_TRUE(round.found) << round.why;
  EXPECT_EQ(round.ducking_cells, 0);
  EXPECT_GT(round.length, 5.0);
}
