#include "maskctl/skeleton/bvh_to_smpl.hpp"

#include <cmath>
#include <string>

#include "maskctl/core/error.hpp"
#include "maskctl/core/file_extension.hpp"
#include "maskctl/skeleton/forward_kinematics.hpp"
#include "maskctl/skeleton/motion_export.hpp"

namespace maskctl {

JointPositions bvh_to_smpl22(const BvhClip& clip, const RetargetMap& map, float fps, RetargetReport* report) {
  // A skeleton-only file is valid BVH but no motion: said here rather than as an empty array
  // that every later step would refuse with less to go on.
  if (clip.frames == 0) throw Error({clip.source}, "Frames: 0: the file holds a skeleton but no motion");
  JointPositions out = resample(apply_retarget(map, clip.skeleton, forward_kinematics(clip), report), fps);
  for (int t = 0; t < out.frames; ++t)
    for (int j = 0; j < out.joints; ++j)
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(out.at(t, j)[c]))
          throw Error({clip.source}, "forward kinematics gave a non-finite position for joint " + std::to_string(j) +
                                         " in frame " + std::to_string(t) + " (values too large for single precision?)");
  return out;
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
