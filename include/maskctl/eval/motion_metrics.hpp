#pragma once
// Motion quality without a learned evaluator (METHOD.md 6.3), over global joints [T, 22, 3] at
// 20 fps: foot skating ratio, max acceleration, and the hand-crafted kinetic and geometric
// features whose Frechet distances are FID_k and FID_g (AIST++ / Bailando style).
#include <vector>

#include "maskctl/skeleton/motion.hpp"

namespace maskctl::eval {

// Feet 10 and 11; a transition skates when the foot is below 0.05 m in both frames and both its
// horizontal speed and the 5-frame box-smoothed speed exceed 0.5 m/s. Skating transitions /
// (T - 1); either foot counts once.
double foot_skating_ratio(const JointPositions& j);

// Largest ||x[t+1] - 2 x[t] + x[t-1]|| over joints and frames (metres per frame^2).
double max_acceleration(const JointPositions& j);

// The q-quantile (0..1, nearest rank) of every joint's acceleration magnitude over every frame of
// every motion (metres per frame^2): the data's own bound on how sharply a body moves.
double acceleration_quantile(const std::vector<JointPositions>& motions, double q);

// The q-quantile of every joint's speed ||x[t+1] - x[t]|| (metres per frame), as above.
double speed_quantile(const std::vector<JointPositions>& motions, double q);

// Largest |y[t+1] - y[t]| of one joint (metres per frame): how fast the body's centre rises or
// sinks. A squat-and-rise of half a metre within a few frames keeps every joint's acceleration
// under the data's bound yet is no human motion; the pelvis's vertical speed names it.
double max_vertical_speed(const JointPositions& j, int joint);

// The q-quantile of one joint's |y[t+1] - y[t]| over every frame of every motion (metres per frame).
double vertical_speed_quantile(const std::vector<JointPositions>& motions, int joint, double q);

// Each bone's signed relative change from its median length over the motion's frames, [T * 22]
// row-major with the bone named by its child joint (the pelvis's entry is 0): +0.2 = 20% too long.
std::vector<double> bone_length_changes(const JointPositions& j);

// Largest relative change of any bone (SMPL-22 parent to child) from its median length over the
// motion's frames (0.05 = 5%): what a fixed skeleton would have to absorb.
double max_bone_length_change(const JointPositions& j);

// How far apart the ankles are across the body (along the hips' left-right axis, horizontal), mean
// over frames in metres, and the share of frames in which the legs cross: the left ankle to the
// right of the right one. A narrow "catwalk" gait, which a pose strip's front view shows, reads
// here as a small width and crossed frames.
struct StepWidth {
  double mean_m = 0, crossed_fraction = 0;
};
StepWidth step_width(const JointPositions& j);

// Kinetic features, 3 per joint (66): mean horizontal and vertical kinetic energy per unit mass
// (0.5 v^2, m^2/s^2) and mean acceleration magnitude (m/s^2).
std::vector<double> kinetic_features(const JointPositions& j);

// Geometric features: the fraction of frames in which each of a fixed set of boolean relations
// between body parts holds (Mueller et al. style: hand above head, foot in front of the other
// in the body frame, knee or elbow bent, hands together, feet apart, ...). See the .cpp for the
// list; kGeometricFeatures of them.
inline constexpr int kGeometricFeatures = 18;
std::vector<double> geometric_features(const JointPositions& j);

// Frechet distance between Gaussian fits of two sets of feature rows (each row one sample):
// |mu_a - mu_b|^2 + tr(S_a + S_b - 2 (S_a S_b)^{1/2}). kStandardiseByFirst first scales both sets
// with the mean and std of `a` (the ground truth), as AIST++ does for hand-crafted features of
// different units; kNone uses the rows as they are (learnt embeddings, as Guo et al.'s FID).
enum class FeatureScaling { kStandardiseByFirst, kNone };
double frechet_distance(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b,
                        FeatureScaling scaling = FeatureScaling::kStandardiseByFirst);

// Reference motions (ground truth) beside the motions made for them (reconstructed, generated),
// a pair at a time: the features FID_k and FID_g compare and the mean foot skating of each side,
// what every quality protocol reports.
struct PairedMotionFeatures {
  std::vector<std::vector<double>> kinetic_ref, kinetic_made, geometric_ref, geometric_made;
  double foot_skate_ref_sum = 0, foot_skate_made_sum = 0;
  double step_width_ref_sum = 0, step_width_made_sum = 0, crossed_ref_sum = 0, crossed_made_sum = 0;
  void add(const JointPositions& reference, const JointPositions& made);
  double step_width_ref() const { return step_width_ref_sum / double(kinetic_ref.size()); }
  double step_width_made() const { return step_width_made_sum / double(kinetic_ref.size()); }
  double crossed_ref() const { return crossed_ref_sum / double(kinetic_ref.size()); }
  double crossed_made() const { return crossed_made_sum / double(kinetic_ref.size()); }
  double fid_k() const { return frechet_distance(kinetic_ref, kinetic_made); }
  double fid_g() const { return frechet_distance(geometric_ref, geometric_made); }
  double foot_skate_ref() const { return foot_skate_ref_sum / double(kinetic_ref.size()); }
  double foot_skate_made() const { return foot_skate_made_sum / double(kinetic_ref.size()); }
};

}  // namespace maskctl::eval
