#pragma once
// Export of joint positions [T,22,3] as a BVH on a 22-joint SMPL-like skeleton. Rotations are
// solved from positions: the pelvis and spine3 get full frames from their children (up and
// across), every other joint the shortest swing from its parent, so the facing is continuous
// through any turn. Euler angles (ZXY) are chosen frame to frame to stay continuous too.
// Offsets are in centimetres, as most DCC tools expect.
#include "maskctl/skeleton/motion.hpp"
#include "maskctl/skeleton/skeleton.hpp"

namespace maskctl {

BvhClip smpl_positions_to_bvh(const JointPositions& joints);

}  // namespace maskctl
