// The Ceres skeleton fit against references it does not share code with: a forward kinematics
// written here with rotation matrices, the BVH writer + reader + their own forward kinematics,
// and hand-made stretches whose least-squares answer is known.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/forward_kinematics.hpp"
#include "maskctl/skeleton/skeleton_fit.hpp"
#include "test_util.hpp"

using namespace maskctl;
using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;
namespace sj = smpl22;

namespace {

const double kLen[22] = {0, 0.1, 0.1, 0.12, 0.4, 0.4, 0.13, 0.4, 0.4, 0.06, 0.14, 0.14, 0.12, 0.08, 0.08, 0.1, 0.12, 0.12, 0.27, 0.27, 0.25, 0.25};

BodyProportions body() {
  BodyProportions b;
  for (int j = 1; j < 22; ++j) {
    Vector3d d(sj::kRestDirections[size_t(j)][0], sj::kRestDirections[size_t(j)][1], sj::kRestDirections[size_t(j)][2]);
    b.offsets[size_t(j)] = d * kLen[j];
  }
  b.offsets[sj::kLeftHip] = Vector3d(0.09, -0.06, 0.01);  // hips below and beside the pelvis
  b.offsets[sj::kRightHip] = Vector3d(-0.09, -0.06, 0.01);
  b.offsets[sj::kLeftCollar] = Vector3d(0.07, 0.1, -0.01);
  b.offsets[sj::kRightCollar] = Vector3d(-0.07, 0.1, -0.01);
  return b;
}

// Fit options on body()'s bones (BoneLengths::kGiven).
SkeletonFitOptions on_given_body() {
  SkeletonFitOptions o;
  o.bones = BoneLengths::kGiven;
  o.body = body();
  return o;
}

// Local rotations at frame t: smooth sinusoids; knees bend back and elbows forward (hinges
// about x), the left hip twisted by `hip_twist` about its thigh.
Matrix3d local_rotation(int j, int t, double hip_twist) {
  const double ph = 0.21 * t + 0.37 * j;
  switch (j) {
    case sj::kPelvis: return AngleAxisd(0.6 + 0.02 * t, Vector3d::UnitY()).toRotationMatrix() * AngleAxisd(0.05 * std::sin(ph), Vector3d::UnitX()).toRotationMatrix();
    case sj::kLeftKnee: case sj::kRightKnee: return AngleAxisd(0.6 + 0.5 * std::sin(ph), Vector3d::UnitX()).toRotationMatrix();
    case sj::kLeftElbow: case sj::kRightElbow: return AngleAxisd(-0.7 - 0.4 * std::sin(ph), Vector3d::UnitX()).toRotationMatrix();
    case sj::kLeftHip:
      return AngleAxisd(0.4 * std::sin(ph), Vector3d::UnitX()).toRotationMatrix() * AngleAxisd(hip_twist, Vector3d::UnitY()).toRotationMatrix();
    default:
      if (!has_rotation(j)) return Matrix3d::Identity();
      return AngleAxisd(0.25 * std::sin(ph), Vector3d(0.3, 0.2, 1).normalized()).toRotationMatrix();
  }
}

// Independent forward kinematics with matrices.
JointPositions rigid_motion(int frames, double hip_twist = 0) {
  const BodyProportions b = body();
  JointPositions p = JointPositions::zeros(frames, 22);
  for (int t = 0; t < frames; ++t) {
    Matrix3d R[22];
    Vector3d P[22];
    for (int j = 0; j < 22; ++j) {
      const int a = sj::kParents[size_t(j)];
      if (a < 0) {
        R[0] = local_rotation(0, t, hip_twist);
        P[0] = Vector3d(0.03 * t, 0.92 + 0.01 * std::sin(0.4 * t), 0.05 * t);
      } else {
        R[j] = R[a] * local_rotation(j, t, hip_twist);
        P[j] = P[a] + R[a] * b.offsets[size_t(j)];
      }
      for (int c = 0; c < 3; ++c) p.at(t, j)[c] = float(P[j][c]);
    }
  }
  return p;
}

Vector3d at(const JointPositions& p, int t, int j) { return Vector3d(p.at(t, j)[0], p.at(t, j)[1], p.at(t, j)[2]); }

// Largest standard deviation of any bone's length over the frames.
double worst_bone_std(const JointPositions& p) {
  double worst = 0;
  for (int j = 1; j < 22; ++j) {
    double s = 0, s2 = 0;
    for (int t = 0; t < p.frames; ++t) {
      const double l = (at(p, t, j) - at(p, t, sj::kParents[size_t(j)])).norm();
      s += l, s2 += l * l;
    }
    const double m = s / p.frames;
    worst = std::max(worst, std::sqrt(std::max(0.0, s2 / p.frames - m * m)));
  }
  return worst;
}

// BVH text -> our reader -> its forward kinematics, in metres on the 22 joints.
JointPositions via_bvh(const BodyPose& pose) {
  BvhClip c = parse_bvh(format_bvh(pose_to_bvh(pose)), "fit.bvh");
  JointPositions all = forward_kinematics(c);
  JointPositions out = JointPositions::zeros(all.frames, 22, all.fps);
  for (int t = 0; t < all.frames; ++t)
    for (int j = 0; j < 22; ++j)
      for (int k = 0; k < 3; ++k) out.at(t, j)[k] = all.at(t, c.skeleton.find(std::string(sj::kNames[size_t(j)])))[k] / 100.f;
  return out;
}

// The motion with one bone stretched by `factor` on frames [t0, t1): the child and everything
// below it move out along the bone.
JointPositions stretched(JointPositions p, int joint, double factor, int t0, int t1) {
  for (int t = t0; t < t1; ++t) {
    const Vector3d shift = (at(p, t, joint) - at(p, t, sj::kParents[size_t(joint)])) * (factor - 1);
    for (int k = joint; k < 22; ++k) {
      bool below = false;
      for (int a = k; a >= 0; a = sj::kParents[size_t(a)]) below |= a == joint;
      if (below)
        for (int c = 0; c < 3; ++c) p.at(t, k)[c] += float(shift[c]);
    }
  }
  return p;
}

}  // namespace

TEST(SkeletonFit, RecoversARigidMotion) {
  const JointPositions p = rigid_motion(60);
  SkeletonFitOptions given;
  given.bones = BoneLengths::kGiven;
  given.body = body();
  const SkeletonFitResult g = fit_skeleton(p, given);
  EXPECT_LT(g.max_residual_m, 5e-4);
  for (int j = 1; j < 22; ++j) EXPECT_NEAR(g.pose.body.bone_length(j), body().bone_length(j), 1e-12);
  // Per-motion proportions of a rigid motion are its own: the fit is as exact.
  const SkeletonFitResult m = fit_skeleton(p);
  EXPECT_LT(m.max_residual_m, 1e-3);
  for (int j = 1; j < 22; ++j) EXPECT_NEAR(m.pose.body.bone_length(j), body().bone_length(j), 1e-5) << sj::kNames[size_t(j)];
}

TEST(SkeletonFit, BvhReadBackEqualsTheFittedJoints) {
  const JointPositions p = stretched(rigid_motion(80), sj::kLeftWrist, 1.3, 20, 25);
  const SkeletonFitResult f = fit_skeleton(p);
  EXPECT_LT(test::max_abs_diff(via_bvh(f.pose), f.joints), 1e-3);
  EXPECT_LT(worst_bone_std(f.joints), 1e-4);
  EXPECT_GT(worst_bone_std(p), 1e-2);  // the input's forearm did change length
}

TEST(SkeletonFit, AStretchedBoneIsFittedNotFollowed) {
  const JointPositions rigid = rigid_motion(80);
  const JointPositions p = stretched(rigid, sj::kLeftWrist, 1.3, 20, 25);
  SkeletonFitOptions o = on_given_body();
  o.focus_above = 0;  // least squares alone (the focus pass trades its sum of squares for the max: below)
  const SkeletonFitResult f = fit_skeleton(p, o);
  // The wrist is 0.3 x 0.25 = 7.5 cm off the reachable sphere. The closed-form swing pose leaves
  // all of it at the wrist; least squares spreads it over the arm: a smaller worst error and a
  // smaller sum of squares.
  const JointPositions swing = pose_joints(swing_pose(p, body()));
  auto sum_sq = [&](const JointPositions& q) {
    double s = 0;
    for (int t = 0; t < p.frames; ++t)
      for (int j = 0; j < 22; ++j) s += (at(q, t, j) - at(p, t, j)).squaredNorm();
    return s;
  };
  SkeletonFitResult sw;
  residual_between(swing, p, sw);
  EXPECT_NEAR(sw.max_residual_m, 0.075, 1e-3);
  EXPECT_LT(f.max_residual_m, sw.max_residual_m - 0.01);
  EXPECT_LT(sum_sq(f.joints), sum_sq(swing));
  EXPECT_EQ(f.worst_joint == sj::kLeftWrist || f.worst_joint == sj::kLeftElbow, true);
  EXPECT_GE(f.worst_frame, 20);
  EXPECT_LT(f.worst_frame, 25);
  // Frames away from the stretch stay exact.
  for (int t : {0, 10, 40, 79})
    for (int j = 0; j < 22; ++j) EXPECT_LT((at(f.joints, t, j) - at(rigid, t, j)).norm(), 2e-3) << t << " " << j;
}

TEST(SkeletonFit, TheKneeHingeDecidesTheHipTwist) {
  // Positions cannot see a twist of the thigh; the hinge prior makes the knee bend in its plane,
  // which the zero-twist swing pose does not.
  const JointPositions p = rigid_motion(30, 0.7);
  SkeletonFitOptions o = on_given_body();
  const SkeletonFitResult f = fit_skeleton(p, o);
  const BodyPose swing = swing_pose(p, body());
  const Vector3d shin = body().offsets[sj::kLeftAnkle].normalized();
  double worst_fit = 0, worst_swing = 0;
  for (int t = 0; t < p.frames; ++t) {
    worst_fit = std::max(worst_fit, std::abs((f.pose.local[size_t(t)][sj::kLeftKnee] * shin).x()));
    worst_swing = std::max(worst_swing, std::abs((swing.local[size_t(t)][sj::kLeftKnee] * shin).x()));
    EXPECT_LT((f.pose.local[size_t(t)][sj::kLeftKnee] * shin).z(), 0.0);  // bends backwards
  }
  EXPECT_LT(worst_fit, 0.05);
  EXPECT_GT(worst_swing, 0.2);
  EXPECT_LT(f.max_residual_m, 1e-3);
}

TEST(SkeletonFit, WeightsKeepPinnedJointsCloser) {
  const JointPositions p = stretched(rigid_motion(40), sj::kLeftWrist, 1.3, 20, 25);
  SkeletonFitOptions o = on_given_body();
  const SkeletonFitResult plain = fit_skeleton(p, o);
  o.weights.assign(size_t(p.frames) * 22, 1.f);
  for (int t = 20; t < 25; ++t) o.weights[size_t(t) * 22 + sj::kLeftWrist] = 30.f;
  const SkeletonFitResult pinned = fit_skeleton(p, o);
  double plain_wrist = 0, pinned_wrist = 0;
  for (int t = 20; t < 25; ++t) {
    plain_wrist = std::max(plain_wrist, (at(plain.joints, t, sj::kLeftWrist) - at(p, t, sj::kLeftWrist)).norm());
    pinned_wrist = std::max(pinned_wrist, (at(pinned.joints, t, sj::kLeftWrist) - at(p, t, sj::kLeftWrist)).norm());
  }
  EXPECT_LT(pinned_wrist, 0.5 * plain_wrist);
}

TEST(SkeletonFit, RealCaptureFitsWithinMillimetres) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data";
  // At 20 fps interpolated chords shorten bones a little; the fit absorbs that.
  JointPositions p = bvh_file_to_smpl22(dir / "dataset-2_walk-turn-right_normal_001.bvh", bandai_namco_map(), 20.f);
  const SkeletonFitResult f = fit_skeleton(p);
  EXPECT_LT(f.mean_residual_m, 2e-3);
  EXPECT_LT(f.max_residual_m, 1e-2);
  EXPECT_LT(worst_bone_std(f.joints), 1e-4);
}

// The written-out chain Jacobians against Ceres' automatic differentiation of the same cost
// (FitDerivatives::kAutomatic): a wrong entry would move the Levenberg-Marquardt steps and so the
// fit, which every frame here needs (bones stretched and jittered, joints off the rigid body).
TEST(SkeletonFit, AnalyticChainJacobiansMatchAutomatic) {
  JointPositions p = stretched(stretched(rigid_motion(40), sj::kLeftElbow, 1.3, 5, 25), sj::kRightKnee, 0.85, 10, 30);
  std::mt19937 rng(7);
  std::normal_distribution<float> jitter(0.f, 0.01f);
  for (float& v : p.xyz) v += jitter(rng);
  SkeletonFitOptions automatic;
  automatic.derivatives = FitDerivatives::kAutomatic;
  const SkeletonFitResult a = fit_skeleton(p, automatic), b = fit_skeleton(p);
  ASSERT_GT(a.max_residual_m, 0.01);  // the fit had work to do
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_NEAR(a.mean_residual_m, b.mean_residual_m, 1e-7);
  double worst = 0;
  for (size_t i = 0; i < a.joints.xyz.size(); ++i) worst = std::max(worst, double(std::abs(a.joints.xyz[i] - b.joints.xyz[i])));
  EXPECT_LT(worst, 1e-5);
}

TEST(SkeletonFit, BadInputIsRejectedWithItsReason) {
  JointPositions p = rigid_motion(5);
  JointPositions wrong = JointPositions::zeros(5, 21);
  EXPECT_NE((SkeletonFitJob{&wrong, {}}).Validate().find("22 joints"), std::string::npos);
  JointPositions nan = p;
  nan.at(2, 3)[1] = std::nanf("");
  EXPECT_NE((SkeletonFitJob{&nan, {}}).Validate().find("non-finite"), std::string::npos);
  SkeletonFitOptions o;
  o.weights.assign(7, 1.f);
  EXPECT_NE((SkeletonFitJob{&p, o}).Validate().find("weights"), std::string::npos);
  SkeletonFitOptions g;
  g.bones = BoneLengths::kGiven;  // no body given
  EXPECT_NE((SkeletonFitJob{&p, g}).Validate().find("no length"), std::string::npos);
  EXPECT_THROW(fit_skeleton(nan), Error);
  EXPECT_EQ((SkeletonFitJob{&p, {}}).Validate(), "");
}

namespace {

// Largest |p[t+1] - 2 p[t] + p[t-1]| over joints and frames (m/frame^2).
double largest_acceleration(const JointPositions& p) {
  double worst = 0;
  for (int t = 1; t + 1 < p.frames; ++t)
    for (int j = 0; j < p.joints; ++j) {
      double s = 0;
      for (int c = 0; c < 3; ++c) {
        const double a = double(p.at(t + 1, j)[c]) - 2.0 * p.at(t, j)[c] + p.at(t - 1, j)[c];
        s += a * a;
      }
      worst = std::max(worst, std::sqrt(s));
    }
  return worst;
}

}  // namespace

// tests/fixtures/fit_arm_flip.npy: a motion the shipped model generated for the main job
// (objectives/waypoint_path.yaml, seed 2), as control handed it to the fit, with the pelvis and the
// left wrist pinned on every frame as its goals pin them. Its joints accelerate at most
// 0.083 m/frame^2; fitted with each frame's second solve started from its own first-pass answer,
// the right arm swung the other way round at frame 92 alone and the wrist reached 0.134 (the
// control loop then judged the body implausible and retried it for 1,800 decoder passes).
TEST(SkeletonFit, ASmoothInputStaysSmoothWhereOneFramesFirstSolveSwingsAnArmTheOtherWay) {
  const NpyArray a = read_npy(std::filesystem::path(MASKCTL_SOURCE_DIR) / "tests/fixtures/fit_arm_flip.npy");
  ASSERT_EQ(a.shape, (std::vector<int64_t>{160, 22, 3}));
  JointPositions in = JointPositions::zeros(160, 22);
  in.xyz = a.data;
  SkeletonFitOptions o;
  o.weights.assign(size_t(160 * 22), 1.f);
  for (int t = 0; t < 160; ++t) o.weights[size_t(t * 22 + sj::kPelvis)] = o.weights[size_t(t * 22 + sj::kLeftWrist)] = 51.f;
  const SkeletonFitResult r = fit_skeleton(in, o);
  EXPECT_NEAR(largest_acceleration(in), 0.083, 0.001);
  EXPECT_LT(largest_acceleration(r.joints), largest_acceleration(in) + 0.01);
  EXPECT_LT(r.max_residual_m, 0.06);
}

// The bound of skeleton/fit_residual_bound.hpp by hand: a forearm of 0.25 m stretched by 30% on
// five frames is 7.5 cm long, so some joint of it must end 3.75 cm from its target; a fit free to
// pick the forearm's length could split the 7.5 cm range four ways (1.875 cm). And the fit itself
// can never read below it (the triangle inequality, not our solver).
TEST(FitResidualBound, AStretchedForearmForcesHalfItsStretchOnAnyFit) {
  const JointPositions rigid = rigid_motion(80);
  const FitResidualBound none = fit_residual_bound(rigid, body());
  EXPECT_LT(none.max_m, 1e-6);
  EXPECT_LT(none.any_lengths_m, 1e-6);

  const JointPositions p = stretched(rigid, sj::kLeftWrist, 1.3, 20, 25);
  const FitResidualBound b = fit_residual_bound(p, body());
  EXPECT_NEAR(b.max_m, 0.3 * 0.25 / 2, 1e-6);
  EXPECT_NEAR(b.any_lengths_m, 0.3 * 0.25 / 4, 1e-6);
  EXPECT_EQ(b.joint, sj::kLeftWrist);
  EXPECT_EQ(b.other, sj::kLeftElbow);
  EXPECT_GE(b.frame, 20);
  EXPECT_LT(b.frame, 25);

  SkeletonFitOptions o = on_given_body();
  const SkeletonFitResult f = fit_skeleton(p, o);
  EXPECT_NEAR(f.residual_bound.max_m, b.max_m, 1e-12);
  EXPECT_GE(f.max_residual_m, b.max_m - 1e-6);
}

// Joints hung on one rigid frame keep their mutual distances: the left leg moved 4 cm outwards on
// one frame leaves every bone of it as long as before but the pelvis-to-hip one (0.1086 -> 0.1435 m,
// half-gap 1.75 cm), and moves the hips 0.18 -> 0.22 m apart (half-gap 2 cm): the sibling pair decides.
TEST(FitResidualBound, SiblingsOfOneRigidFrameCountAsAPair) {
  JointPositions p = rigid_motion(10);
  const Vector3d out = (at(p, 3, sj::kLeftHip) - at(p, 3, sj::kRightHip)).normalized() * 0.04;
  for (int j : {int(sj::kLeftHip), int(sj::kLeftKnee), int(sj::kLeftAnkle), int(sj::kLeftFoot)})
    for (int c = 0; c < 3; ++c) p.at(3, j)[c] += float(out[c]);
  const FitResidualBound b = fit_residual_bound(p, body());
  EXPECT_NEAR(b.max_m, 0.02, 1e-5);
  EXPECT_EQ(std::min(b.joint, b.other), int(sj::kLeftHip));
  EXPECT_EQ(std::max(b.joint, b.other), int(sj::kRightHip));
  EXPECT_EQ(b.frame, 3);
  EXPECT_NEAR(b.any_lengths_m, 0.01, 1e-5);
  EXPECT_THROW(fit_residual_bound(JointPositions::zeros(4, 21), body()), Error);
}

// A straight arm whose upper arm and forearm each grow by 2 cm: each bone alone forces 1 cm, but
// the wrist is then 4 cm beyond the reach of the shoulder's chain, so some joint is 2 cm off.
TEST(FitResidualBound, AStraightChainCannotReachFartherThanItsBones) {
  JointPositions rest = JointPositions::zeros(3, 22);
  const BodyProportions b = body();
  for (int t = 0; t < 3; ++t)
    for (int j = 1; j < 22; ++j)
      for (int c = 0; c < 3; ++c) rest.at(t, j)[c] = rest.at(t, sj::kParents[size_t(j)])[c] + float(b.offsets[size_t(j)][c]);
  EXPECT_LT(fit_residual_bound(rest, b).max_m, 1e-6);
  const JointPositions p = stretched(stretched(rest, sj::kLeftElbow, 1 + 0.02 / 0.27, 1, 2), sj::kLeftWrist, 1 + 0.02 / 0.25, 1, 2);
  const FitResidualBound r = fit_residual_bound(p, b);
  EXPECT_NEAR(r.max_m, 0.02, 1e-5);
  EXPECT_EQ(r.frame, 1);
  EXPECT_EQ(std::max(r.joint, r.other), int(sj::kLeftWrist));
  EXPECT_TRUE(std::min(r.joint, r.other) == sj::kLeftShoulder || std::min(r.joint, r.other) == sj::kLeftCollar);
  EXPECT_NEAR(r.any_lengths_m, 0.02 / 4, 1e-5);  // a fit free to lengthen each bone by 1 cm: 0.5 cm per bone
  SkeletonFitOptions o;
  o.bones = BoneLengths::kGiven;
  o.body = b;
  EXPECT_GE(fit_skeleton(p, o).max_residual_m, r.max_m - 1e-6);
}

// The focus pass (SkeletonFitOptions::focus_above): least squares leaves most of a stretched
// forearm's 7.5 cm at the wrist; reweighting the joints above 2 cm (the test sets it) moves the worst residual
// toward the triangle inequality's floor (3.75 cm) without crossing it, and leaves the frames
// away from the stretch as they were.
TEST(SkeletonFit, TheFocusPassBringsTheWorstJointTowardTheBound) {
  const JointPositions rigid = rigid_motion(80);
  const JointPositions p = stretched(rigid, sj::kLeftWrist, 1.3, 20, 25);
  SkeletonFitOptions o = on_given_body();
  o.focus_above = 0;
  const SkeletonFitResult plain = fit_skeleton(p, o);
  o.focus_above = 0.02;
  const SkeletonFitResult focused = fit_skeleton(p, o);
  const double floor = 0.3 * 0.25 / 2;
  EXPECT_GE(focused.max_residual_m, floor - 1e-6);
  EXPECT_LT(focused.max_residual_m, plain.max_residual_m - 0.002) << plain.max_residual_m;
  EXPECT_LT(focused.max_residual_m - floor, 0.5 * (plain.max_residual_m - floor));  // at least half the gap closed
  std::printf("worst residual: least squares %.4f m, focused %.4f m, floor %.4f m\n", plain.max_residual_m, focused.max_residual_m, floor);
  for (int t : {0, 10, 40, 79})
    for (int j = 0; j < 22; ++j) EXPECT_LT((at(focused.joints, t, j) - at(plain.joints, t, j)).norm(), 1e-6) << t << " " << j;
  o.focus_rounds = -1;
  EXPECT_THROW(fit_skeleton(p, o), Error);
}
