#include "maskctl/skeleton/bvh_to_smpl.hpp"

#include "maskctl/skeleton/forward_kinematics.hpp"

namespace maskctl {

JointPositions bvh_to_smpl22(const BvhClip& clip, const RetargetMap& map, float fps) {
  return resample(apply_retarget(map, clip.skeleton, forward_kinematics(clip)), fps);
}

JointPositions bvh_file_to_smpl22(const std::filesystem::path& path, const RetargetMap& map, float fps) {
  return bvh_to_smpl22(read_bvh(path), map, fps);
}

}  // namespace maskctl
