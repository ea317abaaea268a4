#include <gtest/gtest.h>

#include <array>
#include <random>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/goals/objectives.hpp"
#include "maskctl/goals/physical.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/retarget.hpp"
#include "maskctl/skeleton/self_collision.hpp"
#include "test_util.hpp"

using namespace maskctl;
using namespace maskctl::goals;

static CompiledGoals physical_goals(const std::string& goals_yaml, int length) {
  auto dir = test::temp_dir("physical");
  write_text_atomically(dir / "g.yaml", "length: " + std::to_string(length) + "\ngoals:\n" + goals_yaml);
  return compile_goals(dir / "g.yaml");
}

// Every joint at (x0 + dx t, y, 0) (plus 0.05 per joint index in y, so no two coincide).
static torch::Tensor sliding(int T, float dx, float y) {
  torch::Tensor j = torch::zeros({1, T, 22, 3});
  for (int t = 0; t < T; ++t)
    for (int k = 0; k < 22; ++k) j[0][t][k][0] = dx * float(t), j[0][t][k][1] = y + 0.05f * float(k);
  return j;
}

TEST(PhysicalGoals, FootSkatingByHand) {
  // Feet (10, 11) at y = 0.02 + 0.5 and + 0.55 would be in the air: put them on the floor.
  torch::Tensor j = sliding(5, 0.05f, 0.0f);  // 0.05 m per frame = 1 m/s at 20 fps
  j.index_put_({0, torch::indexing::Slice(), 10, 1}, 0.02f);
  j.index_put_({0, torch::indexing::Slice(), 11, 1}, 0.30f);  // lifted: not in contact
  auto g = physical_goals("  - type: foot_skating\n", 5);
  auto ev = g.evaluate(j)[0];
  // Left foot: 1 m/s - 0.5 m/s = 0.5 on each of the 4 steps; right foot: satisfied. Mean over 8 entries.
  EXPECT_NEAR(ev.worst.item<float>(), 0.5f, 1e-4);
  EXPECT_NEAR(ev.error.item<float>(), 0.25f, 1e-4);
  EXPECT_FALSE(ev.pass.item<bool>());
  // Just under the contact height (4.5 cm): lifting it 5 mm is the cheaper fix, 0.005 x 20 = 0.1.
  torch::Tensor low = j.clone();
  low.index_put_({0, torch::indexing::Slice(), 10, 1}, 0.045f);
  EXPECT_NEAR(g.evaluate(low)[0].worst.item<float>(), 0.1f, 1e-4);
  // A foot that stays put passes.
  j.index_put_({0, torch::indexing::Slice(), 10, 0}, 0.3f);
  EXPECT_TRUE(g.evaluate(j)[0].pass.item<bool>());
}

TEST(PhysicalGoals, SpeedAndAccelerationLimitsByHand) {
  // x = 0.01 t^2: speed 0.01 (2t + 1) m/frame, acceleration 0.02 m/frame^2 = 8 m/s^2.
  torch::Tensor j = torch::zeros({1, 6, 22, 3});
  for (int t = 0; t < 6; ++t)
    for (int k = 0; k < 22; ++k) j[0][t][k][0] = 0.01f * float(t * t), j[0][t][k][1] = 0.05f * float(k);
  auto g = physical_goals("  - type: acceleration_limit\n    value: 5\n  - type: speed_limit\n    value: 1.5\n    joint: head\n", 6);
  auto ev = g.evaluate(j);
  EXPECT_NEAR(ev[0].worst.item<float>(), 3.0f, 1e-3);  // 8 - 5
  EXPECT_NEAR(ev[0].error.item<float>(), 3.0f, 1e-3);
  // Steps at 0.2, 0.6, 1.0, 1.4 m/s are within; the last, 0.09 m/frame = 1.8 m/s, is 0.3 over.
  EXPECT_NEAR(ev[1].worst.item<float>(), 0.3f, 1e-4);
  EXPECT_NEAR(ev[1].error.item<float>(), 0.3f / 5, 1e-4);
  // Frames that do not follow each other make no step.
  auto gaps = physical_goals("  - type: speed_limit\n    value: 0.1\n    frames: [0, 2, 4]\n", 6);
  EXPECT_TRUE(gaps.evaluate(j)[0].pass.item<bool>());
  // Defaults are the data's 99.9th percentiles.
  auto d = physical_goals("  - type: speed_limit\n  - type: acceleration_limit\n", 6);
  EXPECT_NEAR(d.spec().goals[0].value, 0.312 * 20, 1e-9);
  EXPECT_NEAR(d.spec().goals[1].value, 0.133 * 400, 1e-9);
  // Weighed per frame: 1 m/s like 5 cm, 1 m/s^2 like 2.5 mm.
  EXPECT_NEAR(d.spec().goals[0].weight, 0.05, 1e-12);
  EXPECT_NEAR(d.spec().goals[1].weight, 0.0025, 1e-12);
}

TEST(PhysicalGoals, SegmentDistanceMatchesTheEigenOneAndFiniteDifferences) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  torch::Tensor pts = torch::empty({64, 4, 3}, torch::kDouble);
  for (int i = 0; i < 64; ++i)
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a) pts[i][k][a] = u(rng);
  pts.requires_grad_(true);
  torch::Tensor d = physical::segment_distance(pts.select(1, 0), pts.select(1, 1), pts.select(1, 2), pts.select(1, 3));
  auto P = pts.detach();
  auto v = [&](int i, int k) { return Eigen::Vector3d(P[i][k][0].item<double>(), P[i][k][1].item<double>(), P[i][k][2].item<double>()); };
  for (int i = 0; i < 64; ++i) EXPECT_NEAR(d[i].item<double>(), skeleton::segment_distance(v(i, 0), v(i, 1), v(i, 2), v(i, 3)), 1e-9);
  d.sum().backward();
  torch::Tensor grad = pts.grad();
  const double h = 1e-6;
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a) {
        std::array<Eigen::Vector3d, 4> e{v(i, 0), v(i, 1), v(i, 2), v(i, 3)}, f = e;
        e[size_t(k)][a] += h, f[size_t(k)][a] -= h;
        const double fd = (skeleton::segment_distance(e[0], e[1], e[2], e[3]) - skeleton::segment_distance(f[0], f[1], f[2], f[3])) / (2 * h);
        EXPECT_NEAR(grad[i][k][a].item<double>(), fd, 1e-5);
      }
}

// The fused self-penetration against the libtorch graph (values and gradients under a random
// upstream gradient) on random bodies, whose pairs' closest points fall inside and on the ends of
// their segments, and its backward against central differences of its forward.
TEST(PhysicalGoals, FusedSelfPenetrationMatchesTheLibtorchReferenceAndFiniteDifferences) {
  torch::manual_seed(11);
  const torch::Tensor j0 = 0.4 * torch::rand({2, 6, 22, 3}, torch::kDouble);
  torch::Tensor probe = physical::self_penetration(j0, 0.0, physical::SelfPenetrationBackend::kLibtorch);
  const torch::Tensor up = torch::randn(probe.sizes(), torch::kDouble);
  auto run = [&](physical::SelfPenetrationBackend b) {
    torch::Tensor j = j0.clone().requires_grad_(true);
    torch::Tensor p = physical::self_penetration(j, 0.01, b);
    (p * up).sum().backward();
    return std::array<torch::Tensor, 2>{p.detach(), j.grad()};
  };
  const auto fused = run(physical::SelfPenetrationBackend::kFused), ref = run(physical::SelfPenetrationBackend::kLibtorch);
  EXPECT_LT((fused[0] - ref[0]).abs().max().item<double>(), 1e-7);  // the reference holds the radii in float
  EXPECT_LT((fused[1] - ref[1]).abs().max().item<double>(), 1e-9);
  auto value = [&](const torch::Tensor& j) { return (physical::self_penetration(j, 0.01) * up).sum().item<double>(); };
  const double h = 1e-7;
  for (int64_t flat = 0; flat < j0.numel(); flat += 37) {
    torch::Tensor a = j0.clone(), b = j0.clone();
    a.view(-1)[flat] += h, b.view(-1)[flat] -= h;
    EXPECT_NEAR(fused[1].view(-1)[flat].item<double>(), (value(a) - value(b)) / (2 * h), 1e-5) << flat;
  }
  const torch::Tensor jf = j0.to(torch::kFloat);
  EXPECT_LT((physical::self_penetration(jf) - physical::self_penetration(jf, 0.0, physical::SelfPenetrationBackend::kLibtorch)).abs().max().item<float>(),
            1e-5f);
}

TEST(PhysicalGoals, SelfCollisionIsTheBodysDeepestPenetrationAndOptimisesAway) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data";
  JointPositions p = bvh_file_to_smpl22(dir / "dataset-2_walk-turn-right_normal_001.bvh", bandai_namco_map(), 20.f);
  p.frames = std::min(p.frames, 40);
  p.xyz.resize(size_t(p.frames) * 66);
  // Frame 10: the left wrist pulled into the belly, 2 cm beside the spine.
  const float offset[3] = {0.02f, 0.f, 0.01f};
  for (int a = 0; a < 3; ++a) p.at(10, smpl22::kLeftWrist)[a] = p.at(10, smpl22::kSpine1)[a] + offset[a];
  const double reference = skeleton::max_self_penetration(p);
  ASSERT_GT(reference, 0.06);
  auto g = physical_goals("  - type: self_collision\n", p.frames);
  torch::Tensor j = features::joints_to_tensor(p).unsqueeze(0);
  EXPECT_NEAR(g.evaluate(j)[0].worst.item<float>(), reference, 1e-5);
  // Gradient descent on the joints alone clears it: the loss is differentiable where it matters.
  torch::Tensor x = j.clone().requires_grad_(true);
  torch::optim::Adam adam({x}, torch::optim::AdamOptions(2e-3));
  for (int it = 0; it < 300; ++it) {
    adam.zero_grad();
    g.evaluate(x)[0].loss.sum().backward();
    adam.step();
  }
  JointPositions after = features::joints_from_tensor(x.detach()[0]);
  EXPECT_LT(skeleton::max_self_penetration(after), 0.01) << "from " << reference << " to " << skeleton::max_self_penetration(after);
}

TEST(PhysicalGoals, SpecErrorsNameTheKey) {
  auto expect_error = [](const std::string& yaml, const std::string& what) {
    try {
      physical_goals(yaml, 10);
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error("  - type: self_collision\n    joints: [head]\n", "no 'joints'");
  expect_error("  - type: speed_limit\n    value: -1\n", "value must be > 0");
  expect_error("  - type: acceleration_limit\n    frames: [1, 2]\n", "at least 3 frames");
  expect_error("  - type: foot_skating\n    contact_height: 0\n", "contact_height must be > 0");
  expect_error("  - type: foot_skate\n", "did you mean 'foot_skating'");
}

TEST(PhysicalGoals, TheExampleInTheDocsCompiles) {
  const std::string doc = read_text_file(std::filesystem::path(MASKCTL_SOURCE_DIR) / "docs" / "goals.md");
  const size_t at = doc.find("**Physical goals**");
  ASSERT_NE(at, std::string::npos);
  const size_t from = doc.find("```yaml\n", at) + 8, to = doc.find("```", from);
  auto g = physical_goals(doc.substr(from, to - from), 30);
  ASSERT_EQ(g.spec().goals.size(), 3u);
  EXPECT_EQ(g.spec().goals[2].joints.size(), 2u);
  EXPECT_EQ(g.evaluate(sliding(30, 0.0f, 0.5f)).size(), 3u);
}
