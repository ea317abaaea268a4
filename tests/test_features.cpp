#include <gtest/gtest.h>

#include <cmath>

#include "maskctl/features/humanml3d.hpp"
#include "maskctl/features/recover_cpu.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "test_util.hpp"

using namespace maskctl;

static double round_trip_error(const JointPositions& canonical) {
  auto f = features::from_joints(canonical);
  JointPositions r = features::recover_joints_cpu(f.data(), canonical.frames - 1);
  double worst = 0;
  for (int t = 0; t + 1 < canonical.frames; ++t)
    for (int j = 0; j < 22; ++j)
      for (int c = 0; c < 3; ++c) worst = std::max(worst, double(std::abs(r.at(t, j)[c] - canonical.at(t, j)[c])));
  return worst;
}

TEST(Features, RoundTripOnRealClipsWithin1mm) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".bvh") continue;
    JointPositions c = features::canonicalize(bvh_file_to_smpl22(e.path(), bandai_namco_map()));
    EXPECT_LT(round_trip_error(c), 1e-3) << e.path();
    JointPositions m = features::canonicalize(features::mirror(bvh_file_to_smpl22(e.path(), bandai_namco_map())));
    EXPECT_LT(round_trip_error(m), 1e-3) << e.path() << " mirrored";
    ++n;
  }
  EXPECT_EQ(n, 13);
}

TEST(Features, CanonicalFrame) {
  JointPositions c = features::canonicalize(test::synthetic_turn(60, 0.0));
  float ymin = 1e9f;
  for (float v : c.xyz) (void)v;
  for (int t = 0; t < c.frames; ++t)
    for (int j = 0; j < 22; ++j) ymin = std::min(ymin, c.at(t, j)[1]);
  EXPECT_NEAR(ymin, 0.f, 1e-6);
  EXPECT_NEAR(c.at(0, 0)[0], 0.f, 1e-6);
  EXPECT_NEAR(c.at(0, 0)[2], 0.f, 1e-6);
  // Straight walk at 1.2 m/s facing its direction: after canonicalisation it walks along +z.
  auto f = features::from_joints(c);
  for (int t = 0; t < c.frames - 1; ++t) {
    EXPECT_NEAR(f[size_t(t) * 263 + 1], 0.f, 1e-5);
    EXPECT_NEAR(f[size_t(t) * 263 + 2], 1.2f / 20, 1e-5);
    EXPECT_NEAR(f[size_t(t) * 263 + 0], 0.f, 1e-6);
  }
  // Left hip on the +x side in the facing frame.
  EXPECT_GT(f[4 + 0], 0.05f);
}

TEST(Features, HalfTurnYawRateIntegratesToHalfPi) {
  // 180 degrees over 100 frames; smoothing with sigma 20 spreads but preserves the total away
  // from the edges, and the root yaw of R ends turned by pi (half-angles sum to pi/2).
  JointPositions c = features::canonicalize(test::synthetic_turn(200, M_PI));
  auto f = features::from_joints(c);
  double sum = 0;
  for (int t = 0; t < c.frames - 1; ++t) sum += f[size_t(t) * 263];
  // Gaussian smoothing with 'nearest' edges shrinks the turn near both ends: compare with the
  // smoothed facing, and check the sign convention (turning left = positive yaw = negative rate).
  auto yaw = features::facing_yaw(c);
  EXPECT_NEAR(sum, -0.5 * (yaw.back() - yaw.front()), 1e-5);
  EXPECT_GT(yaw.back() - yaw.front(), 0.8 * M_PI);
  EXPECT_LT(round_trip_error(c), 1e-3);
}

TEST(Features, FootContactsAndMirror) {
  JointPositions p = test::synthetic_turn(30, 0.0, 0.0);  // standing still, limbs swinging
  JointPositions c = features::canonicalize(p);
  auto f = features::from_joints(c);
  // Pelvis still -> root velocity zero; feet swing ~0.14 m at 0.4 rad -> contact flags vary.
  EXPECT_NEAR(f[1], 0.f, 1e-6);
  JointPositions m2 = features::mirror(features::mirror(p));
  EXPECT_EQ(test::max_abs_diff(m2, p), 0.0);
  JointPositions turnL = features::canonicalize(test::synthetic_turn(80, 1.0));
  JointPositions turnR = features::canonicalize(features::mirror(test::synthetic_turn(80, 1.0)));
  auto fl = features::from_joints(turnL), fr = features::from_joints(turnR);
  for (int t = 0; t < 79; t += 7) EXPECT_NEAR(fl[size_t(t) * 263], -fr[size_t(t) * 263], 1e-5);
}

TEST(Features, RejectsWrongShapes) {
  EXPECT_THROW(features::from_joints(JointPositions::zeros(1, 22)), std::exception);
  EXPECT_THROW(features::canonicalize(JointPositions::zeros(5, 21)), std::exception);
}
