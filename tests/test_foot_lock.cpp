// Foot locking against hand computations: anchors, offsets and eases worked out here, and the
// fit with the lock against eval::foot_skating_ratio (a separate metric) on real capture.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "maskctl/core/error.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/foot_lock.hpp"
#include "maskctl/skeleton/skeleton_fit.hpp"
#include "maskctl/skeleton/smpl22.hpp"
#include "test_util.hpp"

using namespace maskctl;
namespace sj = smpl22;

namespace {

// Every joint at (j/10, 1, 0) except the left toe, ankle and knee, which move along x at
// 0.01 m a frame (0.2 m/s at 20 fps); the toe is on the floor (y 0.01) on the frames `down` says.
JointPositions walking_toe(int frames, auto down) {
  JointPositions p = JointPositions::zeros(frames, 22);
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < 22; ++j) {
      float* q = p.at(t, j);
      q[0] = 0.1f * float(j), q[1] = 1, q[2] = 0;
      if (j == sj::kLeftFoot || j == sj::kLeftAnkle || j == sj::kLeftKnee) q[0] = 0.01f * float(t) + 0.1f * float(j);
      if (j == sj::kLeftFoot) q[1] = down(t) ? 0.01f : 0.2f;
    }
  return p;
}

double smoothstep(double f) { return f * f * (3 - 2 * f); }

}  // namespace

TEST(FootLock, APlantedSlidingFootIsHeldAtItsMeanAndEasedOut) {
  const JointPositions p = walking_toe(40, [](int t) { return t >= 10 && t < 30; });
  FootLockOptions o;  // ramp 4, the knee by half the offset
  o.smoothing = 0;    // the offsets as the anchors make them (the Gaussian is tested below)
  const FootLockResult r = lock_feet(p, o);
  EXPECT_EQ(r.contacts, 1);
  EXPECT_EQ(r.locked_frames, 20);
  const double toe0 = 0.1 * int(sj::kLeftFoot), anchor = 0.01 * (10 + 29) / 2.0 + toe0;
  EXPECT_NEAR(r.max_shift_m, 0.095, 1e-5);  // frames 10 and 29 lie 9.5 frames from the mean
  for (int t = 0; t < 40; ++t) {
    const double raw = 0.01 * t + toe0;
    double offset = 0;
    if (t >= 10 && t < 30) offset = anchor - raw;
    else if (t >= 30 && t <= 33) offset = (1 - smoothstep((t - 29) / 5.0)) * (anchor - (0.01 * 29 + toe0));
    else if (t >= 6 && t < 10) offset = (1 - smoothstep((10 - t) / 5.0)) * (anchor - (0.01 * 10 + toe0));
    SCOPED_TRACE(t);
    EXPECT_NEAR(r.targets.at(t, sj::kLeftFoot)[0], raw + offset, 1e-5);
    EXPECT_NEAR(r.targets.at(t, sj::kLeftAnkle)[0], p.at(t, sj::kLeftAnkle)[0] + offset, 1e-5);
    EXPECT_NEAR(r.targets.at(t, sj::kLeftKnee)[0], p.at(t, sj::kLeftKnee)[0] + 0.5 * offset, 1e-5);
    EXPECT_FLOAT_EQ(r.targets.at(t, sj::kLeftFoot)[1], p.at(t, sj::kLeftFoot)[1]);  // heights kept
    EXPECT_FLOAT_EQ(r.targets.at(t, sj::kLeftFoot)[2], 0.f);
    EXPECT_FLOAT_EQ(r.targets.at(t, sj::kRightFoot)[0], p.at(t, sj::kRightFoot)[0]);  // in the air: untouched
    EXPECT_FLOAT_EQ(r.weights[size_t(t) * 22 + sj::kLeftFoot], t >= 10 && t < 30 ? o.weight : 1.f);
    EXPECT_FLOAT_EQ(r.weights[size_t(t) * 22 + sj::kLeftKnee], 1.f);
  }
}

// A bent leg whose planted foot is held back: the knee target keeps the frame's thigh and shin
// lengths (so the lock asks the fit for no stretch), stays in the plane of hip, old knee and new
// ankle, and bends to the same side; the half-shift knee stretches the thigh.
TEST(FootLock, TheTwoBoneKneeKeepsTheLegsLengthsAndItsBend) {
  JointPositions p = walking_toe(40, [](int t) { return t >= 10 && t < 30; });
  for (int t = 0; t < 40; ++t) {
    const float x = 0.01f * float(t);
    auto set = [&](int j, float px, float py, float pz) { p.at(t, j)[0] = px, p.at(t, j)[1] = py, p.at(t, j)[2] = pz; };
    set(sj::kLeftHip, 0.1f, 0.9f, 0);
    set(sj::kLeftKnee, 0.1f + 0.5f * x, 0.5f, 0.12f);  // bent forward
    set(sj::kLeftAnkle, 0.1f + x, 0.1f, 0);
    set(sj::kLeftFoot, 0.1f + x, p.at(t, sj::kLeftFoot)[1], 0.1f);
  }
  FootLockOptions o;
  o.smoothing = 0;
  o.knee = KneeEdit::kTwoBoneIk;
  const FootLockResult ik = lock_feet(p, o);
  o.knee = KneeEdit::kHalfShift;
  const FootLockResult half = lock_feet(p, o);
  auto v = [](const JointPositions& q, int t, int j) { return Eigen::Vector3d(q.at(t, j)[0], q.at(t, j)[1], q.at(t, j)[2]); };
  double half_stretch = 0;
  for (int t = 0; t < 40; ++t) {
    SCOPED_TRACE(t);
    const Eigen::Vector3d H = v(p, t, sj::kLeftHip), K0 = v(p, t, sj::kLeftKnee), A0 = v(p, t, sj::kLeftAnkle);
    const Eigen::Vector3d K = v(ik.targets, t, sj::kLeftKnee), A = v(ik.targets, t, sj::kLeftAnkle);
    EXPECT_NEAR((K - H).norm(), (K0 - H).norm(), 1e-5);
    EXPECT_NEAR((A - K).norm(), (A0 - K0).norm(), 1e-5);
    EXPECT_NEAR((K - H).dot((A - H).cross(K0 - H).normalized()), 0.0, 1e-5);  // in the plane of H, A, K0
    EXPECT_GT(K[2], 0.05);                                                       // still bent forward
    EXPECT_TRUE(v(half.targets, t, sj::kLeftAnkle).isApprox(A, 1e-6));
    half_stretch = std::max(half_stretch, std::abs((v(half.targets, t, sj::kLeftKnee) - H).norm() - (K0 - H).norm()));
  }
  EXPECT_GT(half_stretch, 0.01);  // what the fit had to absorb before: a thigh 1.3 cm longer
}

TEST(FootLock, TwoContactsCloseTogetherHandOverAlongASmoothstep) {
  // Contacts 5..14 and 18..27: a 3-frame gap (<= 2 x ramp), so the offset goes straight from the
  // first one's exit offset to the second one's entry offset.
  const JointPositions p = walking_toe(40, [](int t) { return (t >= 5 && t < 15) || (t >= 18 && t < 28); });
  FootLockOptions o;
  o.smoothing = 0;
  const FootLockResult r = lock_feet(p, o);
  ASSERT_EQ(r.contacts, 2);
  const double toe0 = 0.1 * int(sj::kLeftFoot);
  auto raw = [&](int t) { return 0.01 * t + toe0; };
  const double a1 = 0.01 * 9.5 + toe0, a2 = 0.01 * 22.5 + toe0;
  const double exit = a1 - raw(14), entry = a2 - raw(18);
  for (int t = 15; t < 18; ++t) {
    const double f = smoothstep((t - 14) / 4.0);
    EXPECT_NEAR(r.targets.at(t, sj::kLeftFoot)[0], raw(t) + (1 - f) * exit + f * entry, 1e-5) << t;
  }
}

TEST(FootLock, TheGaussianSpreadsTheStopAndAddsLessAcceleration) {
  const JointPositions p = walking_toe(40, [](int t) { return t >= 10 && t < 30; });
  FootLockOptions hard, soft;
  hard.smoothing = 0;
  soft.smoothing = 1.5;
  const FootLockResult a = lock_feet(p, hard), b = lock_feet(p, soft);
  // The soft offsets are the hard ones under a Gaussian of 1.5 frames (truncated at 3 sigma, ends
  // repeated), done here by hand.
  auto offset = [&](const FootLockResult& r, int t) { return double(r.targets.at(t, sj::kLeftFoot)[0]) - p.at(t, sj::kLeftFoot)[0]; };
  for (int t = 0; t < 40; ++t) {
    double sum = 0, norm = 0;
    for (int k = -5; k <= 5; ++k) {
      const double g = std::exp(-k * k / (2 * 1.5 * 1.5));
      sum += g * offset(a, std::clamp(t + k, 0, 39)), norm += g;
    }
    EXPECT_NEAR(offset(b, t), sum / norm, 1e-5) << t;
  }
  auto worst_acceleration = [&](const FootLockResult& r) {
    double m = 0;
    for (int t = 1; t + 1 < 40; ++t)
      m = std::max(m, std::abs(double(r.targets.at(t + 1, sj::kLeftFoot)[0]) - 2.0 * r.targets.at(t, sj::kLeftFoot)[0] + r.targets.at(t - 1, sj::kLeftFoot)[0]));
    return m;
  };
  EXPECT_GT(worst_acceleration(a), 0.009);  // the hard lock stops a 0.01 m/frame foot in one frame
  EXPECT_LT(worst_acceleration(b), 0.5 * worst_acceleration(a));
}

TEST(FootLock, FeetThatAreFastHighPinnedOrSlidingFarAreLeftAlone) {
  auto down = [](int t) { return t >= 10 && t < 30; };
  FootLockOptions fast;
  fast.contact_speed = 0.1;  // the toe moves at 0.2 m/s
  EXPECT_EQ(lock_feet(walking_toe(40, down), fast).contacts, 0);
  FootLockOptions low;
  low.contact_height = 0.005;  // the toe is at 0.01 m
  EXPECT_EQ(lock_feet(walking_toe(40, down), low).contacts, 0);
  FootLockOptions near;
  near.max_shift = 0.05;  // it slides 0.095 m from its mean
  EXPECT_EQ(lock_feet(walking_toe(40, down), near).contacts, 0);
  const JointPositions p = walking_toe(40, down);
  std::vector<float> w(size_t(40) * 22, 1.f);
  for (int t = 0; t < 40; ++t) w[size_t(t) * 22 + sj::kLeftAnkle] = 50.f;  // a goal pins the ankle
  const FootLockResult pinned = lock_feet(p, {}, w);
  EXPECT_EQ(pinned.contacts, 0);
  EXPECT_EQ(pinned.weights, w);
  FootLockOptions off;
  off.enabled = false;
  const FootLockResult none = lock_feet(p, off);
  EXPECT_EQ(none.targets.xyz, p.xyz);
}

TEST(FootLock, BadOptionsAreRejectedWithTheirReason) {
  FootLockOptions o;
  o.contact_speed = -1;
  EXPECT_NE(o.Validate().find("contact speed"), std::string::npos);
  o = {};
  o.weight = 0.5f;
  EXPECT_NE(o.Validate().find("weight"), std::string::npos);
  o = {};
  o.smoothing = -1;
  EXPECT_NE(o.Validate().find("smoothing"), std::string::npos);
  o = {};
  o.ramp_frames = -1;
  EXPECT_NE(o.Validate().find("ramp"), std::string::npos);
  EXPECT_THROW(lock_feet(JointPositions::zeros(5, 21), {}), Error);
  SkeletonFitOptions f;
  f.foot_lock.enabled = true;
  f.foot_lock.max_shift = 0;
  const JointPositions p = walking_toe(5, [](int) { return true; });
  EXPECT_NE((SkeletonFitJob{&p, f}).Validate().find("max shift"), std::string::npos);
}

TEST(FootLock, TheFitWithTheLockStopsASkatingFootOfRealCapture) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data";
  JointPositions p = bvh_file_to_smpl22(dir / "dataset-2_walk-turn-right_normal_001.bvh", bandai_namco_map(), kMotionFps);
  // Make the left foot skate: wherever its toe is on the floor, toe and ankle wobble along x by
  // 4 cm at 0.84 m/s peak (a period of 6 frames at 20 fps), as a network's sliding feet do.
  for (int t = 0; t < p.frames; ++t)
    if (p.at(t, sj::kLeftFoot)[1] < 0.05f)
      for (int j : {sj::kLeftFoot, sj::kLeftAnkle}) p.at(t, j)[0] += float(0.04 * std::sin(2 * M_PI * t / 6.0));
  const double skating_in = eval::foot_skating_ratio(p);
  ASSERT_GT(skating_in, 0.05) << "the wobble must skate";
  SkeletonFitOptions plain, locked;
  locked.foot_lock.enabled = true;
  const SkeletonFitResult a = fit_skeleton(p, plain), b = fit_skeleton(p, locked);
  EXPECT_GT(b.foot_contacts, 0);
  EXPECT_LE(b.foot_lock_shift_max_m, locked.foot_lock.max_shift + 1e-9);
  EXPECT_LT(eval::foot_skating_ratio(b.joints), 0.5 * eval::foot_skating_ratio(a.joints));
  // The bones stay the network's (the fit still has a fixed skeleton).
  for (int j = 1; j < 22; ++j) EXPECT_NEAR(b.pose.body.bone_length(j), a.pose.body.bone_length(j), 1e-9) << j;
}
