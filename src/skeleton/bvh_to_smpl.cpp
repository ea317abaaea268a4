#include "maskctl/skeleton/bvh_to_smpl.hpp"

#include "maskctl/core/file_extension.hpp"
#include "maskctl/skeleton/forward_kinematics.hpp"
#include "maskctl/skeleton/motion_export.hpp"

namespace maskctl {

JointPositions bvh_to_smpl22(const BvhClip& clip, const RetargetMap& map, float fps, RetargetReport* report) {
  return resample(apply_retarget(map, clip.skeleton, forward_kinematics(clip), report), fps);
}

JointPositions bvh_file_to_smpl22(const std::filesystem::path& path, const RetargetMap& map, float fps, RetargetReport* report) {
  return bvh_to_smpl22(read_bvh(path), map, fps, report);
}

JointPositions bvh_file_to_smpl22(const std::filesystem::path& path, float fps, RetargetReport* report) {
  const BvhClip clip = read_bvh(path);
  return bvh_to_smpl22(clip, builtin_map_for(clip.skeleton, path.string()), fps, report);
}

JointPositions read_motion_file(const std::filesystem::path& path, RetargetReport* report) {
  if (lower_extension(path) == ".bvh") return bvh_file_to_smpl22(path, kMotionFps, report);
  return read_joints_npy(path);
}

}  // namespace maskctl
