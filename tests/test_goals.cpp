#include <gtest/gtest.h>

#include <cmath>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/control/route_objective.hpp"
#include "maskctl/goals/capsule_clearance.hpp"
#include "maskctl/goals/objectives.hpp"
#include "maskctl/goals/polygon_reference.hpp"
#include "test_util.hpp"

using namespace maskctl;
using namespace maskctl::goals;
namespace fs = std::filesystem;

// A motion of T frames where every joint sits at (x(t), y_j, z(t)): easy to compute by hand.
static torch::Tensor line_motion(int T, float x0, float dx, float y, float z) {
  torch::Tensor j = torch::zeros({1, T, 22, 3});
  for (int t = 0; t < T; ++t)
    for (int k = 0; k < 22; ++k) {
      j[0][t][k][0] = x0 + dx * float(t);
      j[0][t][k][1] = y + 0.05f * float(k);
      j[0][t][k][2] = z;
    }
  return j;
}

static CompiledGoals compile_text(const std::string& yaml, const std::string& name = "g.yaml") {
  auto dir = test::temp_dir("goals");
  write_text_atomically(dir / name, yaml);
  return compile_goals(dir / name);
}

TEST(Goals, HeadHeightByHand) {
  // head is joint 15: y = 1.0 + 0.75 = 1.75 at every frame.
  auto g = compile_text("length: 10\ngoals:\n  - type: head_height\n    op: '<='\n    value: 1.5\n    frames: [first, mid, last]\n    tolerance: 0.05\n"
                        "  - type: head_height\n    op: '='\n    value: 1.70\n    frames: [0]\n");
  auto ev = g.evaluate(line_motion(10, 0, 0.1f, 1.0f, 0));
  EXPECT_NEAR(ev[0].error.item<float>(), 0.25f, 1e-6);
  EXPECT_FALSE(ev[0].pass.item<bool>());
  EXPECT_NEAR(ev[1].error.item<float>(), 0.05f, 1e-6);
  // Loss (GoalLoss::kHingeMeanMax): the bound moved 5 mm inside, v' = 0.255 at all three frames:
  // mean 0.255 + max 0.255.
  EXPECT_NEAR(ev[0].loss.item<float>(), 0.51f, 1e-5);
}

TEST(Goals, MeanSquareLossIsTheOldDefinition) {
  auto dir = test::temp_dir("goals_ms");
  write_text_atomically(dir / "g.yaml", "length: 10\ngoals:\n  - type: head_height\n    op: '<='\n    value: 1.5\n    frames: [first, mid, last]\n");
  GoalLossOptions o;
  o.shape = GoalLoss::kMeanSquare;
  auto g = compile_goals(dir / "g.yaml", 0, 0, o);
  EXPECT_NEAR(g.evaluate(line_motion(10, 0, 0.1f, 1.0f, 0))[0].loss.item<float>(), 0.0625f, 1e-6);  // 0.25^2
}

TEST(Goals, HingeLossKeepsItsGradientNearTheBoundAndReachesZeroInside) {
  // One entry 1 mm over a bound: mean square's gradient is 2e-3, the hinge's stays 2 (mean + max).
  torch::Tensor s = torch::full({1, 1}, 0.001, torch::requires_grad());
  GoalLossOptions hinge, square;
  square.shape = GoalLoss::kMeanSquare;
  goal_loss(s, true, hinge).sum().backward();
  EXPECT_NEAR(s.grad().item<float>(), 2.0f, 1e-6);
  s.grad().zero_();
  goal_loss(s, true, square).sum().backward();
  EXPECT_NEAR(s.grad().item<float>(), 0.002f, 1e-6);
  // Inside by more than the solve margin: no loss; inside by less: still pushed (the margin).
  EXPECT_EQ(goal_loss(torch::full({1, 1}, -0.006), true, hinge).item<float>(), 0.f);
  EXPECT_NEAR(goal_loss(torch::full({1, 1}, -0.002), true, hinge).item<float>(), 0.006f, 1e-6);
  // A distance to a target (not one-sided) gets no margin.
  EXPECT_NEAR(goal_loss(torch::full({1, 1}, 0.002), false, hinge).item<float>(), 0.004f, 1e-6);
}

TEST(Goals, ToleranceZeroMeansFloatPrecisionAndConvergedMeansOneMillimetre) {
  // Every joint's x at 1 + v for a region |x| <= 1 with tolerance 0: v = 3e-6 passes (float
  // precision, kFloatTolerance = 1e-5), v = 2e-5 fails.
  auto g = compile_text("length: 4\ngoals:\n  - type: region\n    box: {min: [-1, null, null], max: [1, null, null]}\n    tolerance: 0.0\n"
                        "  - type: head_height\n    op: '<='\n    value: 1.74\n    frames: all\n    tolerance: 0.05\n");
  auto over = [&](float v) { return g.evaluate(line_motion(4, 1.0f + v, 0.f, 1.0f, 0)); };
  EXPECT_TRUE(over(3e-6f)[0].pass.item<bool>());
  EXPECT_FALSE(over(2e-5f)[0].pass.item<bool>());
  // Head at 1.75, 1 cm over its bound: passes its 5 cm tolerance, but has not converged (1 mm).
  auto ev = over(0.f);
  EXPECT_TRUE(ev[1].pass.item<bool>());
  EXPECT_FALSE(ev[1].converged.item<bool>());
  EXPECT_TRUE(ev[0].converged.item<bool>());
}

TEST(Goals, PolygonSignedDistanceIsNegativeInside) {
  std::vector<std::array<double, 2>> square = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  torch::Tensor p = torch::tensor({0.5f, 0.f, 0.f, 1.5f, 0.f, 0.f}).view({2, 3});
  torch::Tensor d = polygon_signed_outside_distance(square, p);
  EXPECT_NEAR(d[0].item<float>(), -0.5f, 1e-5);  // 0.5 from the right side, inside
  EXPECT_NEAR(d[1].item<float>(), 0.5f, 1e-5);
}

TEST(Goals, FeetOnAWalkableFloorAreNoCollision) {
  // A body standing on the floor object: the floor is walkable (its name), so an obstacle goal
  // over every joint sees only the box 2 m away; naming the floor otherwise makes it an obstacle.
  auto dir = test::temp_dir("goalwalk");
  for (const char* name : {"floor", "slab"}) {
    write_text_atomically(dir / "s.yaml", std::string("voxel: 0.04\nobjects:\n  - name: ") + name + "\n    box: {size: [6, 0.1, 6]}\n    translate: [0, -0.05, 0]\n"
                                          "  - name: crate\n    box: {size: [0.5, 0.5, 0.5]}\n    translate: [2.0, 0.25, 0]\n");
    write_text_atomically(dir / "g.yaml", "scene: s.yaml\nlength: 3\ngoals:\n  - type: obstacle\n    margin: 0.02\n");
    auto g = compile_goals(dir / "g.yaml");
    auto ev = g.evaluate(line_motion(3, 0.f, 0.f, 0.0f, 0.f));  // pelvis on the floor, joints up to 1.05 m
    if (std::string(name) == "floor") EXPECT_NEAR(ev[0].worst.item<float>(), 0.f, 1e-6);
    else EXPECT_NEAR(ev[0].worst.item<float>(), 0.02f, 0.01f);  // the pelvis sits on the slab's top: margin
  }
}

TEST(Goals, RegionBoxIsHsi3Definition) {
  // All joints at x = 0.5 + 0.1 t, z = 1.5: relu(x-1) per frame, relu(z-1) = 0.5 always.
  auto g = compile_text("length: 10\ngoals:\n  - type: region\n    box: {min: [-1, null, -1], max: [1, null, 1]}\n");
  auto ev = g.evaluate(line_motion(10, 0.5f, 0.1f, 1.0f, 1.5f));
  double sum = 0;
  for (int t = 0; t < 10; ++t) sum += std::max(0.0, 0.5 + 0.1 * t - 1.0) + 0.5;  // four hinges, two non-zero at most
  EXPECT_NEAR(ev[0].error.item<float>(), sum / 10 / 4, 1e-5);
  EXPECT_NEAR(ev[0].worst.item<float>(), 0.5f, 1e-5);  // z is 0.5 out everywhere, x at most 0.4 (t = 9)
}

TEST(Goals, PolygonDistanceMatchesCgal) {
  std::vector<std::array<double, 2>> poly = {{-1, -1}, {2, -1}, {2, 0.5}, {0.5, 0.5}, {0.5, 2}, {-1, 2}};  // L-shape
  torch::Tensor pts = torch::rand({200, 3}) * 5 - 2;
  torch::Tensor d = polygon_outside_distance(poly, pts);
  for (int i = 0; i < 200; ++i) {
    double ref = cgal_polygon_outside_distance(poly, pts[i][0].item<double>(), pts[i][2].item<double>());
    EXPECT_NEAR(d[i].item<double>(), ref, 1e-5);
  }
}

TEST(Goals, WaypointAndTrajectoryByHand) {
  auto g = compile_text("length: 11\ngoals:\n  - type: waypoint\n    joint: pelvis\n    frame: 10\n    position: [2.0, null, 0.0]\n"
                        "  - type: trajectory\n    joint: pelvis\n    polyline: [[0, 0], [1, 0]]\n    frames: {from: 0, to: 10}\n");
  auto ev = g.evaluate(line_motion(11, 0, 0.1f, 1.0f, 0.3f));
  // Pelvis at frame 10: (1.0, 1.0, 0.3); target (2, free, 0) -> sqrt(1 + 0.09).
  EXPECT_NEAR(ev[0].error.item<float>(), std::sqrt(1.09f), 1e-5);
  // Trajectory walks 0..1 in x over 11 frames exactly as the pelvis: only the z offset 0.3 remains.
  EXPECT_NEAR(ev[1].error.item<float>(), 0.3f, 1e-5);
  EXPECT_NEAR(ev[1].worst.item<float>(), 0.3f, 1e-5);
}

TEST(Goals, ObstacleCeilingAndFloorWithAScene) {
  auto dir = test::temp_dir("goalscene");
  write_text_atomically(dir / "s.yaml", "voxel: 0.02\nobjects:\n  - name: floor\n    plane: {size: [6, 6]}\n"
                                        "  - name: pillar\n    box: {size: [0.4, 2.0, 0.4]}\n    translate: [1.0, 1.0, 0.0]\n"
                                        "  - name: beam\n    box: {size: [6, 0.2, 0.4]}\n    translate: [0, 1.5, -1.5]\n");
  write_text_atomically(dir / "g.yaml", "scene: s.yaml\nlength: 11\ngoals:\n  - type: obstacle\n    joints: [pelvis]\n    margin: 0.0\n"
                                        "  - type: under_ceiling\n    joint: head\n  - type: ground_contact\n    joints: [left_foot]\n");
  auto g = compile_goals(dir / "g.yaml");
  // Pelvis (joint 0, y = 1.0) walks along x through the pillar (x in [0.8, 1.2]) at z = 0.
  torch::Tensor m = line_motion(11, 0.5f, 0.05f, 1.0f, 0.0f);
  auto ev = g.evaluate(m);
  // Deepest penetration: at x = 1.0 (frame 10), 0.2 m inside the pillar's side faces.
  EXPECT_NEAR(ev[0].error.item<float>(), 0.2f, 0.02f);
  EXPECT_FALSE(ev[0].pass.item<bool>());
  // No beam above z = 0: the ceiling test passes; the foot (y = 1.5) is above the floor.
  EXPECT_TRUE(ev[1].pass.item<bool>());
  EXPECT_NEAR(ev[2].error.item<float>(), 0.0f, 1e-6);
  // Under the beam (z = -1.5, underside at 1.4): head at 1.75 -> 0.35 m too high.
  auto ev2 = g.evaluate(line_motion(11, -1.0f, 0.0f, 1.0f, -1.5f));
  EXPECT_NEAR(ev2[1].error.item<float>(), 0.35f, 1e-3);
  // Feet below the floor: left foot (joint 10) at y = -0.6 + 0.5 = -0.1.
  auto ev3 = g.evaluate(line_motion(11, -1.0f, 0.0f, -0.6f, 2.0f));
  EXPECT_NEAR(ev3[2].error.item<float>(), 0.1f, 1e-4);
  // Loss gradients flow back to the joints.
  torch::Tensor mm = m.clone().requires_grad_(true);
  g.total_loss(mm).sum().backward();
  EXPECT_GT(mm.grad().abs().sum().item<float>(), 0.f);
}

// A pillar 0.4 x 2 x 0.4 m at x = 1 (faces at x = 0.8 and 1.2), nothing else.
static CompiledGoals pillar_goals() {
  auto dir = test::temp_dir("capsules");
  write_text_atomically(dir / "s.yaml", "voxel: 0.02\nobjects:\n  - name: pillar\n    box: {size: [0.4, 2.0, 0.4]}\n    translate: [1.0, 1.0, 0.0]\n");
  write_text_atomically(dir / "g.yaml", "scene: s.yaml\nlength: 4\ngoals:\n  - type: obstacle\n    capsules: true\n");
  return compile_goals(dir / "g.yaml");
}

// By hand: every joint on the vertical line x = 0.5, z = 0, beside the pillar's face at x = 0.8,
// so every capsule sample is 0.3 m from it and clears it by 0.3 m less its radius.
TEST(Goals, CapsuleClearanceIsTheDistanceLessTheRadiusByHand) {
  auto g = pillar_goals();
  const auto& grid = g.scene()->obstacle_sdf;
  torch::Tensor j = line_motion(3, 0.5f, 0.f, 0.3f, 0.f);
  const auto radius = capsule_points(j).second;
  ASSERT_EQ(radius.size(0), 105);
  EXPECT_FLOAT_EQ(radius[0].item<float>(), 0.09f);  // pelvis - left hip
  for (auto backend : {CapsuleClearanceBackend::kFused, CapsuleClearanceBackend::kLibtorch}) {
    int64_t outside = -1;
    torch::Tensor c = capsule_clearance(grid, j, &outside, backend);
    ASSERT_EQ(c.sizes(), (std::vector<int64_t>{1, 3, 105}));
    EXPECT_LT((c - (0.3 - radius)).abs().max().item<float>(), 2e-3f);
    EXPECT_EQ(outside, 0);
  }
}

// The fused op against the libtorch graph: values and joint gradients under a random upstream
// gradient, in float and double, on bodies in and around the pillar, some limbs inside it past
// its middle (where the escape turns the gradient toward the pelvis).
TEST(Goals, CapsuleClearanceFusedMatchesTheLibtorchReference) {
  auto g = pillar_goals();
  const auto& grid = g.scene()->obstacle_sdf;
  torch::manual_seed(5);
  torch::Tensor base = line_motion(8, 0.45f, 0.f, 0.3f, 0.f);
  // Frame by frame the body moves toward the pillar; joints scatter by up to 0.45 m in x and z.
  base.select(3, 0).add_(torch::arange(8).view({1, 8, 1}) * 0.05f);
  torch::Tensor j0 = base + 0.45 * (torch::rand(base.sizes()) - 0.5) * torch::tensor({2.f, 0.2f, 1.f});
  j0.index_put_({torch::indexing::Slice(), torch::indexing::Slice(), 0}, base.select(2, 0));  // pelvis outside
  j0.index_put_({0, 3, 21}, torch::tensor({1.15f, 1.0f, 0.0f}));  // the right wrist inside, nearer the far face
  for (auto dtype : {torch::kFloat, torch::kDouble}) {
    const torch::Tensor jd = j0.to(dtype);
    const torch::Tensor up = torch::randn({1, 8, 105}, dtype);
    auto run = [&](CapsuleClearanceBackend b) {
      torch::Tensor j = jd.clone().requires_grad_(true);
      int64_t outside = -1;
      torch::Tensor c = capsule_clearance(grid, j, &outside, b);
      (c * up).sum().backward();
      return std::make_tuple(c.detach(), j.grad(), outside);
    };
    auto [cf, gf, of] = run(CapsuleClearanceBackend::kFused);
    auto [cr, gr, orf] = run(CapsuleClearanceBackend::kLibtorch);
    EXPECT_EQ(cf.scalar_type(), dtype);
    EXPECT_GT((cr < 0).sum().item<int64_t>(), 5) << "some samples inside the pillar";
    EXPECT_LT((cf - cr).abs().max().item<double>(), 1e-6);
    EXPECT_LT((gf - gr).abs().max().item<double>(), 1e-5);
    EXPECT_EQ(of, orf);
  }
  // The wrist inside, nearer the far face (x = 1.2): its field points on through the pillar (+x);
  // the escape sends it back toward the pelvis (-x), in both backends.
  for (auto backend : {CapsuleClearanceBackend::kFused, CapsuleClearanceBackend::kLibtorch}) {
    torch::Tensor j = j0.clone().requires_grad_(true);
    capsule_clearance(grid, j, nullptr, backend).select(2, 104).sum().backward();  // the last sample: the right wrist itself
    EXPECT_NEAR(j.grad()[0][3][21][0].item<float>(), -1.f, 1e-3f);
  }
}

static std::string spec_error(const std::string& yaml) {
  try {
    compile_text(yaml, "bad.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(GoalSpec, ErrorsCarryLineColumnAndSuggestions) {
  std::string e = spec_error("length: 10\ngoals:\n  - type: head_hieght\n    op: '<='\n    value: 1\n    frames: [0]\n");
  EXPECT_NE(e.find("bad.yaml:3:11"), std::string::npos) << e;
  EXPECT_NE(e.find("head_height"), std::string::npos) << e;
  e = spec_error("length: 10\ngoals:\n  - type: waypoint\n    joint: left_wrst\n    frame: 3\n    position: [0, 0, 0]\n");
  EXPECT_NE(e.find("left_wrist"), std::string::npos);
  EXPECT_NE(e.find("bad.yaml:4"), std::string::npos) << e;
  e = spec_error("length: 10\ngoals:\n  - type: waypoint\n    frame: 30\n    position: [0, 0, 0]\n");
  EXPECT_NE(e.find("outside the motion"), std::string::npos) << e;
  e = spec_error("length: 30\ngoals:\n  - type: waypoint\n    time: 5\n    position: [0, 0, 0]\n");
  EXPECT_NE(e.find("time 5 s is outside the motion's 1.45 s"), std::string::npos) << e;  // frame 29 at 20 fps
  e = spec_error("length: 10\ngoals:\n  - type: head_height\n    op: '<='\n    value: .nan\n    frames: [0]\n");
  EXPECT_NE(e.find("finite"), std::string::npos) << e;
  e = spec_error("length: 10\ngoals:\n  - type: obstacle\n");
  EXPECT_NE(e.find("scene"), std::string::npos) << e;
  e = spec_error("length: 10\ngoals:\n  - type: waypoint\n    frame: 1\n    positon: [0, 0, 0]\n");
  EXPECT_NE(e.find("did you mean 'position'"), std::string::npos) << e;
  e = spec_error("length: 10\ngoals:\n  - type: trajectory\n    file: none.csv\n");
  EXPECT_NE(e.find("not found"), std::string::npos) << e;
  e = spec_error("length: ten\ngoals: []\n");
  EXPECT_NE(e.find("bad.yaml:1"), std::string::npos) << e;
}

// A spec that could be read two ways is refused, naming the key, rather than read one way.
TEST(GoalSpec, ASpecReadableTwoWaysIsRefused) {
  const std::string head = "length: 10\ngoals:\n  - type: ";
  // yaml-cpp keeps a key given twice and returns the first: this goal was silently a waypoint.
  std::string e = spec_error(head + "waypoint\n    type: region\n    frame: 3\n    position: [0, 0, 0]\n");
  EXPECT_NE(e.find("bad.yaml:4:5"), std::string::npos) << e;
  EXPECT_NE(e.find("'type' is given twice"), std::string::npos) << e;
  e = spec_error(head + "waypoint\n    frame: 3\n    frames: all\n    position: [0, 0, 0]\n");
  EXPECT_NE(e.find("not both 'frame' and 'frames'"), std::string::npos) << e;
  e = spec_error("length: 10\nseconds: 4\ngoals: []\n");
  EXPECT_NE(e.find("bad.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("not both"), std::string::npos) << e;
  // Every axis free: the goal held at every frame whatever the body did.
  e = spec_error(head + "waypoint\n    frame: 3\n    position: [null, null, null]\n");
  EXPECT_NE(e.find("at least one coordinate"), std::string::npos) << e;
  // A bow tie has two insides; a corner visited twice pinches the ring into two.
  const std::string region = head + "region\n    polygon: ";
  e = spec_error(region + "[[-1, -1], [1, 1], [1, -1], [-1, 1]]\n");
  EXPECT_NE(e.find("bad.yaml:4:14"), std::string::npos) << e;
  EXPECT_NE(e.find("cross or touch"), std::string::npos) << e;
  EXPECT_NE(spec_error(region + "[[0, 0], [2, 0], [1, 1], [2, 2], [0, 2], [1, 1]]\n").find("cross or touch"), std::string::npos);
  EXPECT_NE(spec_error(region + "[[0, 0], [1, 0], [0, 0]]\n").find("3 distinct"), std::string::npos);
  // The first corner repeated to close the ring, as GIS tools write it, and a corner given twice
  // in a row are the square of four corners.
  for (const char* ring : {"[[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]]", "[[-1, -1], [1, -1], [1, -1], [1, 1], [-1, 1]]"}) {
    GoalSpec spec = parse_goal_spec(region + ring + "\n", "ring.yaml");
    ASSERT_EQ(spec.goals.size(), 1u);
    EXPECT_EQ(spec.goals[0].polygon.size(), 4u) << ring;
  }
}

TEST(GoalSpec, ShippedSpecsCompile) {
  fs::path dir = fs::path(MASKCTL_SOURCE_DIR) / "objectives";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(compile_goals(e.path())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 7);
  for (const char* f : {"hsi1_head_height.yaml", "hsi2_overhead_barrier.yaml", "hsi3_region.yaml"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
}

TEST(RouteForGoals, ACorridorOverSomeFramesKeepsTheRouteInside) {
  // Walls with inner faces at x = +-0.26 from z = 1 to 3: the 0.52 m corridor is crowded, so a
  // planner free to choose goes round the walls. The spec's corridor box |x| <= 0.25 holds only
  // over frames 20..40, but the start (0, 0) and the arrival (0, 4) lie in it: the route stays in.
  auto dir = test::temp_dir("corridor");
  write_text_atomically(dir / "s.yaml", "voxel: 0.04\nobjects:\n  - name: floor\n    plane: {size: [8, 8]}\n"
                                        "  - name: wall_l\n    box: {size: [0.2, 2.0, 2.0]}\n    translate: [0.36, 1.0, 2.0]\n"
                                        "  - name: wall_r\n    box: {size: [0.2, 2.0, 2.0]}\n    translate: [-0.36, 1.0, 2.0]\n");
  write_text_atomically(dir / "g.yaml", "scene: s.yaml\nlength: 60\ngoals:\n  - type: obstacle\n"
                                        "  - type: region\n    joints: all\n    frames: {from: 20, to: 40}\n"
                                        "    box: {min: [-0.25, null, null], max: [0.25, null, null]}\n"
                                        "  - type: waypoint\n    joint: pelvis\n    frame: last\n    position: [0.0, null, 4.0]\n");
  auto g = compile_goals(dir / "g.yaml");
  JointPositions plain = JointPositions::zeros(60, 22);
  for (int t = 0; t < 60; ++t)
    for (int k = 0; k < 22; ++k) plain.at(t, k)[1] = 0.9f, plain.at(t, k)[2] = 4.f * float(t) / 59.f;
  ASSERT_TRUE(control::needs_route(g.spec()));
  RoutePlan p = control::plan_for_goals(g, plain);
  ASSERT_TRUE(p.found) << p.why;
  for (const auto& q : p.polyline) EXPECT_LE(std::abs(q[0]), 0.25 - RouteOptions{}.body_radius + 1e-6);
}

TEST(RouteForGoals, AWholeMotionRegionWithNoSceneTakesALoopInsideIt) {
  // HSI-3's spec: a straight 5.9 m walk leaves the 2 m square; the route loops inside it, the
  // pelvis a body radius (0.22 m) in from the sides. With a pelvis waypoint the spec says where
  // to go itself, and no loop is planned.
  auto g = compile_goals(fs::path(MASKCTL_SOURCE_DIR) / "objectives" / "hsi3_region.yaml");
  JointPositions plain = JointPositions::zeros(g.spec().length, 22);
  for (int t = 0; t < plain.frames; ++t)
    for (int k = 0; k < 22; ++k) plain.at(t, k)[1] = 0.9f, plain.at(t, k)[2] = 0.05f * float(t);
  ASSERT_TRUE(control::needs_route(g.spec()));
  RoutePlan p = control::plan_for_goals(g, plain);
  ASSERT_TRUE(p.found) << p.why;
  EXPECT_TRUE(p.loop);
  ASSERT_EQ(int(p.pelvis.size()), g.spec().length);
  for (const auto& q : p.pelvis) EXPECT_LE(std::max(std::abs(q[0]), std::abs(q[1])), 1.0 - RouteOptions{}.body_radius + 1e-6);
  EXPECT_GT(p.length, 3.0);  // it walks on (1 m/s, slowed only where it bends hardest), not on the spot
  auto dir = test::temp_dir("region_waypoint");
  write_text_atomically(dir / "g.yaml", "length: 60\ngoals:\n  - type: region\n    joints: all\n    frames: all\n"
                                        "    box: {min: [-1, null, -1], max: [1, null, 1]}\n"
                                        "  - type: waypoint\n    joint: pelvis\n    frame: last\n    position: [0.5, null, 0.5]\n");
  EXPECT_FALSE(control::needs_route(compile_goals(dir / "g.yaml").spec()));
}

// The route as the Logits Regularizer's targets: the pelvis on every frame, x and z the route's,
// y the unconstrained motion's pelvis height at that frame; no other joint.
TEST(RouteForGoals, RouteTargetsPlaceThePelvisAtTheRouteAndThePlainHeight) {
  JointPositions plain = JointPositions::zeros(3, 22);
  for (int t = 0; t < 3; ++t) plain.at(t, 0)[1] = 0.9f + 0.01f * float(t), plain.at(t, 15)[1] = 1.6f;
  const std::vector<std::vector<std::array<double, 2>>> routes{{{0.0, 0.0}, {0.1, 0.2}, {0.3, 0.5}}};
  control::JointTargets t = control::route_targets(routes, {plain});
  ASSERT_EQ(t.Validate(), "");
  EXPECT_EQ(t.mask.sum().item<int64_t>(), 3);
  EXPECT_TRUE(t.mask.select(2, 0).all().item<bool>());
  EXPECT_NEAR(t.position[0][2][0][0].item<double>(), 0.3, 1e-6);
  EXPECT_NEAR(t.position[0][2][0][1].item<double>(), 0.92, 1e-6);
  EXPECT_NEAR(t.position[0][2][0][2].item<double>(), 0.5, 1e-6);
  EXPECT_NEAR(t.position[0][1][0][1].item<double>(), 0.91, 1e-6);
  EXPECT_THROW(control::route_targets(routes, {plain, plain}), Error);
}

TEST(Goals, QuickGoalsAreTheYamlGoalsTheyStandFor) {
  auto dir = test::temp_dir("quick_goals");
  write_text_atomically(dir / "s.yaml", "objects:\n  - name: crate\n    box: {size: [0.8, 1.0, 0.8]}\n    translate: [0, 0.5, 2]\n");
  GoalSpec yaml = parse_goal_spec(
      "scene: s.yaml\nlength: 60\ngoals:\n"
      "  - {name: avoid_scene, type: obstacle, capsules: true, margin: 0.03, frames: all}\n"
      "  - {name: arrive, type: waypoint, joint: pelvis, frame: last, position: [0.5, null, 4], tolerance: 0.25}\n",
      dir / "g.yaml");
  GoalSpec quick;
  quick.length = 60;
  QuickGoals q;
  q.avoid = true;
  q.avoid_margin = 0.03;
  q.arrive = true;
  q.arrive_xz = {0.5, 4};
  q.arrive_tolerance = 0.25;
  add_quick_goals(quick, q);
  ASSERT_EQ(quick.goals.size(), yaml.goals.size());
  for (size_t i = 0; i < 2; ++i) {
    const Goal &a = quick.goals[i], &b = yaml.goals[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.joints, b.joints);
    EXPECT_EQ(a.frames, b.frames);
    EXPECT_EQ(a.tolerance, b.tolerance);
    EXPECT_EQ(a.margin, b.margin);
    EXPECT_EQ(a.capsules, b.capsules);
    EXPECT_EQ(a.axes, b.axes);
    ASSERT_EQ(a.targets.size(), b.targets.size());
    for (size_t k = 0; k < a.targets.size(); ++k) EXPECT_EQ(a.targets[k], b.targets[k]);
  }
  GoalSpec none;
  EXPECT_THROW(add_quick_goals(none, q), Error);  // no length to resolve "every frame" against
  // 60 frames are 2.95 s: 12 m/s covers 35.4 m. 30 m away is far but possible; 300 (centimetres
  // given as metres) is not, and the error names the flag and the distance.
  QuickGoals far = q;
  far.arrive_xz = {0, 30};
  GoalSpec ok;
  ok.length = 60;
  EXPECT_NO_THROW(add_quick_goals(ok, far));
  far.arrive_xz = {0, 300};
  GoalSpec typo;
  typo.length = 60;
  try {
    add_quick_goals(typo, far);
    ADD_FAILURE() << "an arrival 300 m away in 2.95 s was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--arrive 0,300 is 300 m"), std::string::npos) << e.what();
  }
  far.arrive_xz = {std::nan(""), 1};
  EXPECT_THROW(add_quick_goals(typo, far), Error);
}

TEST(Goals, ABareMeshBecomesASceneWithAFloorUnderItAndTheArrival) {
  auto dir = test::temp_dir("bare_mesh");
  // A crate 0.8 m wide and 1 m tall, 2 m away, in centimetres with z up, as an OBJ.
  std::string obj;
  const float X[2] = {-40, 40}, Y[2] = {160, 240}, Z[2] = {0, 100};  // file axes: y ahead, z up
  for (float x : X)
    for (float y : Y)
      for (float z : Z) obj += "v " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "\n";
  // vertex index = 1 + 4i + 2j + k for (X[i], Y[j], Z[k]); faces of the cube, any orientation
  obj += "f 1 2 4\nf 1 4 3\nf 5 7 8\nf 5 8 6\nf 1 5 6\nf 1 6 2\nf 3 4 8\nf 3 8 7\nf 1 3 7\nf 1 7 5\nf 2 6 8\nf 2 8 4\n";
  write_text_atomically(dir / "crate.obj", obj);
  GoalRequest r;
  r.scene = dir / "crate.obj";
  r.units = "cm";
  r.up_axis = "z";
  r.prompt = "a person walks forward";
  r.length = 40;
  r.quick.avoid = true;
  r.quick.arrive = true;
  r.quick.arrive_xz = {0, 5};
  CompiledGoals c = compile_goal_request(r);
  ASSERT_NE(c.scene(), nullptr);
  const auto& objs = c.scene()->scene.objects;
  ASSERT_EQ(objs.size(), 2u);
  EXPECT_EQ(objs[0].name, "floor");
  EXPECT_TRUE(objs[0].walkable);
  EXPECT_TRUE(objs[1].report.closed);
  // z up -> y up maps (x, y, z) to (x, z, -y): the crate stands on the floor, 1 m tall, 1.6..2.4 m behind.
  scene::Box3 b = scene::bounds(objs[1].mesh);
  EXPECT_NEAR(b.min[1], 0.0, 1e-5);
  EXPECT_NEAR(b.max[1], 1.0, 1e-5);
  EXPECT_NEAR(std::abs(b.min[2] + b.max[2]) / 2, 2.0, 1e-5);
  scene::Box3 f = scene::bounds(objs[0].mesh);  // covers the start, the crate and the arrival by 1.5 m
  EXPECT_LE(f.min[2], -1.5 + 1e-4);
  EXPECT_GE(f.max[2], 5 + 1.5 - 1e-4);
  EXPECT_LT(c.scene()->exact_signed_distance({0, 0.5f, (b.min[2] + b.max[2]) / 2}), -0.3f);  // inside the crate
  EXPECT_EQ(c.spec().goals.size(), 2u);
  // A file name with a quote and a backslash is still one path.
  fs::copy_file(dir / "crate.obj", dir / "odd \"crate\\.obj");
  r.scene = dir / "odd \"crate\\.obj";
  EXPECT_EQ(compile_goal_request(r).scene()->scene.objects.size(), 2u);
  r.scene = dir / "crate.txt";
  EXPECT_THROW(compile_goal_request(r), Error);
  r.scene.clear();
  EXPECT_THROW(compile_goal_request(r), Error);  // --avoid without a scene
  // A goal spec's own `scene:` may name a mesh too, read in metres, Y up (it was refused as
  // "expected a mapping for scene" at the mesh's line 1): the same crate written that way.
  std::string metres;
  for (float x : X)
    for (float y : Y)
      for (float z : Z) metres += "v " + std::to_string(x / 100) + " " + std::to_string(z / 100) + " " + std::to_string(-y / 100) + "\n";
  metres += obj.substr(obj.find("f "));
  write_text_atomically(dir / "crate_m.obj", metres);
  write_text_atomically(dir / "spec.yaml", "length: 40\nscene: crate_m.obj\ngoals:\n  - type: obstacle\n");
  CompiledGoals from_spec = compile_goals(dir / "spec.yaml");
  ASSERT_NE(from_spec.scene(), nullptr);
  ASSERT_EQ(from_spec.scene()->scene.objects.size(), 2u);
  EXPECT_EQ(from_spec.scene()->scene.objects[0].name, "floor");
  scene::Box3 m = scene::bounds(from_spec.scene()->scene.objects[1].mesh);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(m.min[c], b.min[c], 1e-5) << c;
    EXPECT_NEAR(m.max[c], b.max[c], 1e-5) << c;
  }
}
