#include "maskctl/skeleton/smpl_bvh.hpp"

#include "maskctl/skeleton/body_pose.hpp"

namespace maskctl {

BvhClip smpl_positions_to_bvh(const JointPositions& p) { return pose_to_bvh(swing_pose(p, estimate_proportions(p))); }

}  // namespace maskctl
