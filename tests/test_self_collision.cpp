#include <gtest/gtest.h>

#include <random>

#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/retarget.hpp"
#include "maskctl/skeleton/self_collision.hpp"
#include "maskctl/skeleton/smpl22.hpp"
#include "test_util.hpp"

using namespace maskctl;
using Eigen::Vector3d;

// Brute force: the minimum over a dense grid of both segments' parameters.
static double grid_distance(const Vector3d& p1, const Vector3d& q1, const Vector3d& p2, const Vector3d& q2) {
  double best = 1e9;
  const int n = 400;
  for (int i = 0; i <= n; ++i)
    for (int k = 0; k <= n; ++k) {
      const double s = double(i) / n, t = double(k) / n;
      best = std::min(best, ((p1 + s * (q1 - p1)) - (p2 + t * (q2 - p2))).norm());
    }
  return best;
}

TEST(SelfCollision, SegmentDistanceByHand) {
  using skeleton::segment_distance;
  // Parallel, 0.3 apart.
  EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 0, 0}, {0, 0.3, 0}, {1, 0.3, 0}), 0.3, 1e-12);
  // Crossing at right angles, one 0.2 above the other.
  EXPECT_NEAR(segment_distance({-1, 0, 0}, {1, 0, 0}, {0, 0.2, -1}, {0, 0.2, 1}), 0.2, 1e-12);
  // Closest at two endpoints: (1, 0, 0) and (2, 1, 0).
  EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {3, 1, 0}), std::sqrt(2.0), 1e-12);
  // Collinear, 0.5 apart end to end.
  EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 0, 0}, {1.5, 0, 0}, {2, 0, 0}), 0.5, 1e-12);
  // A point against a segment.
  EXPECT_NEAR(segment_distance({0.5, 0.4, 0}, {0.5, 0.4, 0}, {0, 0, 0}, {1, 0, 0}), 0.4, 1e-12);
}

TEST(SelfCollision, SegmentDistanceMatchesABruteForceGrid) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 30; ++i) {
    Vector3d p1(u(rng), u(rng), u(rng)), q1(u(rng), u(rng), u(rng)), p2(u(rng), u(rng), u(rng)), q2(u(rng), u(rng), u(rng));
    const double exact = skeleton::segment_distance(p1, q1, p2, q2), grid = grid_distance(p1, q1, p2, q2);
    EXPECT_LE(exact, grid + 1e-12);   // never above any sampled pair
    EXPECT_NEAR(exact, grid, 2e-3);  // and within the grid's step of the best
  }
}

TEST(SelfCollision, NeighboursAreSkippedAndLimbsAreChecked) {
  const auto& c = skeleton::self_collision_capsules();
  auto has = [&](int a0, int a1, int b0, int b1) {
    for (const auto& [i, k] : skeleton::self_collision_pairs()) {
      const auto &x = c[size_t(i)], &y = c[size_t(k)];
      if ((x.from == a0 && x.to == a1 && y.from == b0 && y.to == b1) || (x.from == b0 && x.to == b1 && y.from == a0 && y.to == a1)) return true;
    }
    return false;
  };
  using namespace smpl22;
  EXPECT_TRUE(has(kLeftKnee, kLeftAnkle, kRightKnee, kRightAnkle));     // the shins
  EXPECT_TRUE(has(kLeftElbow, kLeftWrist, kPelvis, kSpine1));           // a forearm and the belly
  EXPECT_TRUE(has(kLeftElbow, kLeftWrist, kRightElbow, kRightWrist));   // the forearms
  EXPECT_FALSE(has(kLeftHip, kLeftKnee, kRightHip, kRightKnee));        // thighs meet at the pelvis
  EXPECT_FALSE(has(kLeftHip, kLeftKnee, kLeftKnee, kLeftAnkle));        // a thigh and its shin
  EXPECT_FALSE(has(kSpine3, kNeck, kLeftShoulder, kLeftElbow));         // the shoulder region
}

// Standing with the arms down, adult proportions (m; +x left, +y up, +z forward), 3 frames.
static JointPositions standing_body() {
  const float xyz[22][3] = {{0, 0.95f, 0},      {0.09f, 0.93f, 0},   {-0.09f, 0.93f, 0},  {0, 1.05f, 0},       {0.1f, 0.52f, 0},
                            {-0.1f, 0.52f, 0},  {0, 1.18f, 0},       {0.1f, 0.1f, 0},     {-0.1f, 0.1f, 0},    {0, 1.25f, 0},
                            {0.1f, 0.03f, 0.12f}, {-0.1f, 0.03f, 0.12f}, {0, 1.45f, 0},   {0.07f, 1.38f, 0},   {-0.07f, 1.38f, 0},
                            {0, 1.6f, 0.02f},   {0.18f, 1.4f, 0},    {-0.18f, 1.4f, 0},   {0.2f, 1.12f, 0},    {-0.2f, 1.12f, 0},
                            {0.22f, 0.88f, 0},  {-0.22f, 0.88f, 0}};
  JointPositions p = JointPositions::zeros(3, 22);
  for (int t = 0; t < 3; ++t)
    for (int j = 0; j < 22; ++j)
      for (int a = 0; a < 3; ++a) p.at(t, j)[a] = xyz[j][a];
  return p;
}

TEST(SelfCollision, CrossedForearmsAreAsDeepAsComputedByHand) {
  JointPositions p = standing_body();
  EXPECT_LT(skeleton::max_self_penetration(p), 1e-9);  // standing straight: nothing touches
  // Frame 1: the forearms cross 40 cm in front of the chest, one 2 cm above the other, at right
  // angles; every other checked pair stays over 10 cm apart.
  using namespace smpl22;
  const Vector3d c(p.at(1, kSpine3)[0], p.at(1, kSpine3)[1], p.at(1, kSpine3)[2]);
  auto put = [&](int j, const Vector3d& v) {
    for (int a = 0; a < 3; ++a) p.at(1, j)[a] = float(v[a]);
  };
  put(kLeftElbow, c + Vector3d(0.1, -0.2, 0.4));
  put(kLeftWrist, c + Vector3d(-0.1, -0.2, 0.4));
  put(kRightElbow, c + Vector3d(0, -0.18, 0.3));
  put(kRightWrist, c + Vector3d(0, -0.18, 0.5));
  // r 0.03 + r 0.03 - 0.02.
  EXPECT_NEAR(skeleton::max_self_penetration(p), 0.04, 1e-5);
}

TEST(SelfCollision, RealCaptureStaysClear) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data";
  // The capsules are calibrated on the data (`maskctl data check`: per-clip maximum 0 at the
  // median, 1.3 cm at the 90th percentile): a plain walk touches nothing.
  JointPositions p = bvh_file_to_smpl22(dir / "dataset-2_walk-turn-right_normal_001.bvh", bandai_namco_map(), 20.f);
  EXPECT_LT(skeleton::max_self_penetration(p), 0.01);
}
