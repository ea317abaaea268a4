#pragma once
// Bounds of a real body, for the physical goals (goals/physical.hpp) and the body priors of
// controlled generation (control/body_prior.hpp). Measured by `maskctl data check` on the train
// split's original clips of the Bandai Namco data retargeted to SMPL-22 at 20 fps (555,256 frames).
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::goals::physical {

// 99.9th percentile of joint acceleration |x[t+1] - 2 x[t] + x[t-1]|, metres per frame^2.
inline constexpr double kDataAccelerationPerFrame999 = 0.133;
// 99.9th percentile of joint speed |x[t+1] - x[t]|, metres per frame.
inline constexpr double kDataSpeedPerFrame999 = 0.312;

// 99.9th percentile of the pelvis's vertical speed |y[t+1] - y[t]|, metres per frame (max 0.094;
// 0.7% of the test split's original clips exceed it once).
inline constexpr double kDataPelvisVerticalSpeedPerFrame999 = 0.0567;

// The same in the units goal specs use.
inline constexpr double kDataAcceleration999 = kDataAccelerationPerFrame999 * kMotionFps * kMotionFps;  // m/s^2
inline constexpr double kDataSpeed999 = kDataSpeedPerFrame999 * kMotionFps;                            // m/s

// Foot skating (eval::foot_skating_ratio): a foot in contact sliding faster than this, m/s.
inline constexpr double kSkateSpeed = 0.5;
// ... counts as in contact below this height above the floor, m.
inline constexpr double kContactHeight = 0.05;

}  // namespace maskctl::goals::physical
