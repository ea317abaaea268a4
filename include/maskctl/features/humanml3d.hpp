#pragma once
// joints [T,22,3] -> the 263-dim HumanML3D feature (METHOD.md section 1.3), T-1 rows.
//
// One deliberate difference from HumanML3D's script: the clip is turned so that the *smoothed*
// facing at frame 0 points to +z (HumanML3D uses the raw facing there). The root rotation that
// R(features) integrates then starts at identity, so R reproduces the input exactly instead of
// a copy rotated by the smoothing residual. HumanML3D's swapped-hip facing bug is not copied.
#include <vector>

#include "maskctl/skeleton/motion.hpp"

namespace maskctl::features {

inline constexpr int kDim = 263;
// Channel groups.
inline constexpr int kRootYawRate = 0, kRootVelXZ = 1, kRootHeight = 3, kRicBegin = 4, kRotBegin = 67,
                     kVelBegin = 193, kContactBegin = 259;

struct Options {
  float contact_threshold = 0.002f;  // squared per-frame displacement, m^2
  float facing_sigma = 20.f;         // frames, Gaussian smoothing of the facing direction
};

// Floor at y = 0, root xz at frame 0 at the origin, smoothed facing at frame 0 along +z.
JointPositions canonicalize(const JointPositions& joints, const Options& opt = {});

// Per-frame yaw of the body's facing (radians, atan2(forward.x, forward.z)), smoothed and
// unwrapped so that it is continuous through any number of turns.
std::vector<double> facing_yaw(const JointPositions& joints, const Options& opt = {});

// Features of an already canonicalized clip; `frames` >= 2. Returns (T-1) * 263 floats.
std::vector<float> from_joints(const JointPositions& canonical, const Options& opt = {});

// Mirror: negate x, swap left and right joints.
JointPositions mirror(const JointPositions& joints);

}  // namespace maskctl::features
