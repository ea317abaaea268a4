// Motion metrics against hand computations and closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "maskctl/core/error.hpp"
#include "maskctl/eval/control_metrics.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/goals/physical_limits.hpp"
#include "maskctl/skeleton/smpl22.hpp"

using namespace maskctl;

namespace {
// All joints at rest 1 m up, except the ones a test moves.
JointPositions still(int frames) {
  auto j = JointPositions::zeros(frames, 22);
  for (int t = 0; t < frames; ++t)
    for (int k = 0; k < 22; ++k) j.at(t, k)[1] = 1.0f;
  return j;
}
}  // namespace

TEST(FootSkating, SlidingFootOnTheFloorSkatesLiftedOrSlowDoesNot) {
  auto j = still(21);
  for (int t = 0; t < 21; ++t) {
    j.at(t, smpl22::kLeftFoot)[0] = 0.05f * t;  // 1 m/s at 20 fps
    j.at(t, smpl22::kLeftFoot)[1] = 0.02f;
  }
  EXPECT_DOUBLE_EQ(eval::foot_skating_ratio(j), 1.0);
  for (int t = 0; t < 21; ++t) j.at(t, smpl22::kLeftFoot)[1] = 0.08f;  // above 5 cm
  EXPECT_DOUBLE_EQ(eval::foot_skating_ratio(j), 0.0);
  for (int t = 0; t < 21; ++t) {
    j.at(t, smpl22::kLeftFoot)[1] = 0.02f;
    j.at(t, smpl22::kLeftFoot)[0] = 0.015f * t;  // 0.3 m/s: below the 0.5 m/s threshold
  }
  EXPECT_DOUBLE_EQ(eval::foot_skating_ratio(j), 0.0);
}

TEST(FootSkating, OnlyTheSlidingHalfCounts) {
  // Transitions 0..9 slide at 2 m/s, 10..19 stand still. Smoothed speed (5-frame box) exceeds
  // 0.5 m/s up to transition 11 (2 + 2 + 0 + 0 + 0) / 5 = 0.8 at t = 11, but the raw speed is 0
  // there, so exactly the 10 sliding transitions count: 10 / 20.
  auto j = still(21);
  for (int t = 0; t < 21; ++t) {
    j.at(t, smpl22::kRightFoot)[2] = 0.1f * std::min(t, 10);
    j.at(t, smpl22::kRightFoot)[1] = 0.0f;
  }
  EXPECT_DOUBLE_EQ(eval::foot_skating_ratio(j), 0.5);
}

TEST(MaxAcceleration, SecondDifferenceOfAParabola) {
  auto j = still(10);
  for (int t = 0; t < 10; ++t) j.at(t, smpl22::kHead)[0] = 0.01f * t * t;  // second difference 0.02
  EXPECT_NEAR(eval::max_acceleration(j), 0.02, 1e-6);
}

TEST(VerticalSpeed, LargestStepOfOneJointsHeightAndItsQuantile) {
  auto j = still(6);
  const float y[6] = {0.9f, 0.88f, 0.80f, 0.85f, 0.85f, 0.86f};  // steps 0.02, 0.08, 0.05, 0, 0.01
  for (int t = 0; t < 6; ++t) j.at(t, smpl22::kPelvis)[1] = y[t], j.at(t, smpl22::kPelvis)[0] = 0.3f * t;  // x moves: not counted
  EXPECT_NEAR(eval::max_vertical_speed(j, smpl22::kPelvis), 0.08, 1e-6);
  EXPECT_NEAR(eval::max_vertical_speed(j, smpl22::kHead), 0.0, 1e-9);
  // Nearest rank over the 5 steps {0, 0.01, 0.02, 0.05, 0.08}: q 0.5 -> the 3rd, q 1 -> the largest.
  EXPECT_NEAR(eval::vertical_speed_quantile({j}, smpl22::kPelvis, 0.5), 0.02, 1e-6);
  EXPECT_NEAR(eval::vertical_speed_quantile({j}, smpl22::kPelvis, 1.0), 0.08, 1e-6);
  EXPECT_THROW(eval::max_vertical_speed(j, 22), Error);
  EXPECT_THROW(eval::vertical_speed_quantile({j}, 0, 1.5), Error);
}

// HSI-2's broken passes (bench/results/hsi2.md): a 0.6 m squat-and-rise of the whole body over 12
// frames. A cosine dip of depth d over N frames peaks at acceleration 2 pi^2 d / N^2 = 0.082 and speed
// pi d / N = 0.157 m/frame: the data's acceleration bound (0.133) lets it through, its pelvis bound
// (0.057) does not.
TEST(VerticalSpeed, NamesTheSquatAndRiseThatAccelerationMisses) {
  auto j = still(40);
  const double pi = std::acos(-1.0), d = 0.6;
  const int N = 12;
  for (int t = 0; t < 40; ++t) {
    const double dip = (t >= 10 && t <= 10 + N) ? 0.5 * d * (1 - std::cos(2 * pi * (t - 10) / N)) : 0.0;
    for (int k = 0; k < 22; ++k) j.at(t, k)[1] -= float(dip);
  }
  EXPECT_LT(eval::max_acceleration(j), goals::physical::kDataAccelerationPerFrame999);
  EXPECT_NEAR(eval::max_acceleration(j), 2 * pi * pi * d / (N * N), 0.01);
  EXPECT_NEAR(eval::max_vertical_speed(j, smpl22::kPelvis), pi * d / N, 0.01);
  EXPECT_GT(eval::max_vertical_speed(j, smpl22::kPelvis), goals::physical::kDataPelvisVerticalSpeedPerFrame999);
}

TEST(StepWidth, AnklesAcrossTheHipsAxisWhicheverWayTheBodyFaces) {
  // Hips 0.2 m apart along the body's left axis; ankles 0.3 m apart for 3 frames, then crossed
  // by 0.1 m for 1: mean (3 * 0.3 - 0.1) / 4 = 0.2 m, crossed 1/4. The same body turned to face
  // +x (its left is then -z) reads the same.
  for (bool turned : {false, true}) {
    auto j = still(4);
    auto put = [&](int t, int k, double across) {
      float* p = j.at(t, k);
      if (turned) p[2] = float(-across);
      else p[0] = float(across);
    };
    for (int t = 0; t < 4; ++t) {
      put(t, smpl22::kLeftHip, 0.1), put(t, smpl22::kRightHip, -0.1);
      put(t, smpl22::kLeftAnkle, t < 3 ? 0.15 : -0.05), put(t, smpl22::kRightAnkle, t < 3 ? -0.15 : 0.05);
    }
    const eval::StepWidth w = eval::step_width(j);
    EXPECT_NEAR(w.mean_m, 0.2, 1e-6) << turned;
    EXPECT_NEAR(w.crossed_fraction, 0.25, 1e-12) << turned;
  }
}

TEST(BoneLengthChanges, EachBoneAgainstItsOwnMedianSigned) {
  // Joint k at x = 0.1 k: every bone has a length of its own. The left forearm (elbow x = 1.8 ->
  // wrist) is 0.2 m in frames 0-3 and 0.3 m in frame 4: median 0.2, so frame 4 reads +0.5 and
  // every other entry 0.
  auto j = still(5);
  for (int t = 0; t < 5; ++t)
    for (int k = 0; k < 22; ++k) j.at(t, k)[0] = 0.1f * float(k);
  for (int t = 0; t < 5; ++t) j.at(t, smpl22::kLeftWrist)[0] = 1.8f + (t < 4 ? 0.2f : 0.3f);
  const auto c = eval::bone_length_changes(j);
  ASSERT_EQ(c.size(), size_t(5 * 22));
  for (int t = 0; t < 5; ++t)
    for (int k = 0; k < 22; ++k) EXPECT_NEAR(c[size_t(t * 22 + k)], t == 4 && k == smpl22::kLeftWrist ? 0.5 : 0.0, 1e-5) << t << " " << k;
  EXPECT_NEAR(eval::max_bone_length_change(j), 0.5, 1e-5);
}

TEST(KineticFeatures, ConstantVelocityHasKnownEnergyAndNoAcceleration) {
  auto j = still(30);
  for (int t = 0; t < 30; ++t)
    for (int k = 0; k < 22; ++k) j.at(t, k)[0] = 0.1f * t, j.at(t, k)[1] = 1.0f + 0.05f * t;  // 2 m/s in x, 1 m/s in y
  auto f = eval::kinetic_features(j);
  ASSERT_EQ(f.size(), 66u);
  EXPECT_NEAR(f[0], 0.5 * 4.0, 1e-4);  // horizontal
  EXPECT_NEAR(f[1], 0.5 * 1.0, 1e-4);  // vertical
  EXPECT_NEAR(f[2], 0.0, 1e-3);        // acceleration
}

TEST(GeometricFeatures, HandAboveHeadIsCountedPerFrame) {
  auto j = still(10);
  for (int t = 0; t < 10; ++t) {
    j.at(t, smpl22::kHead)[1] = 1.6f;
    j.at(t, smpl22::kLeftWrist)[1] = t < 4 ? 1.9f : 1.0f;  // above the head in 4 of 10 frames
    j.at(t, smpl22::kLeftHip)[0] = 0.1f, j.at(t, smpl22::kRightHip)[0] = -0.1f;
  }
  auto f = eval::geometric_features(j);
  ASSERT_EQ(int(f.size()), eval::kGeometricFeatures);
  EXPECT_DOUBLE_EQ(f[0], 0.4);
  EXPECT_DOUBLE_EQ(f[1], 0.0);
}

TEST(FrechetDistance, MatchesTheClosedFormForGaussians) {
  // After standardising by a's statistics, a ~ N(0, 1) and b ~ N(2, 1.5^2) per dimension:
  // FD = sum_d (2^2 + (1.5 - 1)^2) = 4.25 per dimension, 8.5 for two independent dimensions.
  std::mt19937 rng(4);
  std::normal_distribution<double> n01(0, 1);
  std::vector<std::vector<double>> a, b;
  for (int i = 0; i < 40000; ++i) {
    a.push_back({3 + 0.5 * n01(rng), -1 + 2 * n01(rng)});
    b.push_back({3 + 0.5 * (2 + 1.5 * n01(rng)), -1 + 2 * (2 + 1.5 * n01(rng))});
  }
  EXPECT_NEAR(eval::frechet_distance(a, b), 8.5, 0.15);
  EXPECT_NEAR(eval::frechet_distance(a, a), 0.0, 1e-6);
}

TEST(ControlErrors, HandComputedFromDistances) {
  // Four entries: 0.1, 0.3, 0.6 and 0.0 m -> mean 0.25, one of four beyond 0.5 m.
  auto c = eval::control_errors({0.1, 0.3, 0.6, 0.0});
  EXPECT_NEAR(c.avg, 0.25, 1e-12);
  EXPECT_NEAR(c.loc, 0.25, 1e-12);
  EXPECT_EQ(c.traj, 1);
  EXPECT_EQ(c.traj_20cm, 1);
  // Exactly 0.5 m is not beyond 0.5 m; 0.3 m is beyond 0.2 m only.
  auto d = eval::control_errors({0.5, 0.3});
  EXPECT_EQ(d.loc, 0);
  EXPECT_EQ(d.traj, 0);
  EXPECT_EQ(d.traj_20cm, 1);
  auto m = eval::mean_control_errors({c, d});
  EXPECT_NEAR(m.avg, (0.25 + 0.4) / 2, 1e-12);
  EXPECT_NEAR(m.traj, 0.5, 1e-12);
  EXPECT_THROW(eval::control_errors({}), Error);
}
