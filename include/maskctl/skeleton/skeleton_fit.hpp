#pragma once
// Fits a fixed skeleton to joint positions [T,22,3] (issue 17): bone offsets that never change
// and per-frame joint rotations that minimise the joint-position error, plus priors that make
// the answer unique and animator-shaped:
//   smoothness  each joint's rotation changes little from frame to frame (|vec(q_t^-1 q_t+1)|)
//   twist       a bone does not spin about itself when nothing observes it (|vec(q) . bone|)
//   hinges      knees and elbows bend in their plane (no sideways component) and one way
// Solved with Ceres (Levenberg-Marquardt, a small sparse problem per frame) over increments on
// the closed-form swing pose (body_pose.hpp), on `threads` cores.
#include <string>
#include <vector>

#include "maskctl/skeleton/body_pose.hpp"
#include "maskctl/skeleton/fit_residual_bound.hpp"
#include "maskctl/skeleton/foot_lock.hpp"

namespace maskctl {

enum class BoneLengths {
  kPerMotion,  // the motion's own median bone lengths (estimate_proportions)
  kGiven,      // `SkeletonFitOptions::body`, e.g. the data's mean skeleton
};

// How the solver gets the joint-position Jacobians of each kinematic chain.
enum class FitDerivatives {
  kAnalytic,   // written out (the default: the same fit in about half the time, bench/results/skeleton.md)
  kAutomatic,  // Ceres' automatic differentiation, the reference the analytic ones are tested against
};

struct SkeletonFitOptions {
  BoneLengths bones = BoneLengths::kPerMotion;
  BodyProportions body;        // used with kGiven
  double smoothness = 0.02;    // metres of joint error one unit of rotation change is worth
  double twist = 0.01;
  double hinge = 0.05;
  // Least squares spreads a stretched bone's error unevenly (the end of a chain takes most), so
  // the fit's worst joint sat about 1 cm above fit_residual_bound's floor. Where a frame still
  // has a joint farther than `focus_above` from its target, that frame is solved again with each
  // such joint's weight raised by its residual / focus_above (reweighted least squares toward the
  // largest error), up to `focus_rounds` times, keeping a round only where the frame's largest
  // residual falls. 0 turns it off.
  double focus_above = 0.025;  // metres, chosen on val (bench/results/skeleton_fit_focus_val.md)
  int focus_rounds = 6;  // chosen on val with focus_above (bench/results/skeleton_fit_focus_val.md)
  int max_iterations = 8;  // per frame and pass: positions settle in 3, a thigh's twist the hinge decides in ~8
  int threads = 0;  // 0: all cores
  FitDerivatives derivatives = FitDerivatives::kAnalytic;
  // Optional per joint and frame weights of the position error [T*22] (empty: all 1), so that
  // joints a goal pins are kept closer than the rest.
  std::vector<float> weights;
  // Off here (a fit reproduces what it is given); generated outputs turn it on
  // (GenerateOptions::fit). With it the fit's targets are the locked feet, and the residual is
  // measured against them.
  FootLockOptions foot_lock{.enabled = false};
  std::string Validate(const JointPositions& joints) const;  // "" when fine
};

struct SkeletonFitResult {
  BodyPose pose;
  JointPositions joints;           // pose_joints(pose)
  double mean_residual_m = 0;      // mean distance fitted-to-input over joints and frames
  double max_residual_m = 0;       // the largest
  int worst_frame = 0, worst_joint = 0;
  int foot_contacts = 0, foot_locked_frames = 0;  // what the foot lock held (0 without it)
  double foot_lock_shift_max_m = 0;               // the largest horizontal move it made to a foot
  // The least max residual any fit on these bone lengths could reach on these targets
  // (fit_residual_bound.hpp): max_residual_m minus it is what the solver and its priors leave.
  FitResidualBound residual_bound;
  int iterations = 0;
  double seconds = 0;
};

// Distance statistics between two [T,22,3] motions (the fit's residual).
void residual_between(const JointPositions& a, const JointPositions& b, SkeletonFitResult& into);

struct SkeletonFitJob {
  const JointPositions* joints = nullptr;
  SkeletonFitOptions options;
  std::string Validate() const;
  SkeletonFitResult Run() const;  // throws maskctl::Error when Validate() fails
};

// Shorthand for SkeletonFitJob{&joints, options}.Run().
SkeletonFitResult fit_skeleton(const JointPositions& joints, const SkeletonFitOptions& options = {});

}  // namespace maskctl
