#pragma once
// The whole conversion a user runs on a mocap clip: BVH -> forward kinematics -> retarget to
// SMPL-22 (metres, Y up) -> resample to the target frame rate.
#include <filesystem>

#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/motion.hpp"
#include "maskctl/skeleton/retarget.hpp"

namespace maskctl {

JointPositions bvh_to_smpl22(const BvhClip& clip, const RetargetMap& map, float fps = kMotionFps, RetargetReport* report = nullptr);
JointPositions bvh_file_to_smpl22(const std::filesystem::path& path, const RetargetMap& map, float fps = kMotionFps,
                                  RetargetReport* report = nullptr);
// The same with the built-in map the file's joint names pick (builtin_map_for).
JointPositions bvh_file_to_smpl22(const std::filesystem::path& path, float fps = kMotionFps, RetargetReport* report = nullptr);

// Joints from either file a user holds: a .npy [T, 22, 3] (what generate and convert write) or a
// .bvh retargeted by the built-in map its names pick, at the model's 20 fps.
JointPositions read_motion_file(const std::filesystem::path& path, RetargetReport* report = nullptr);

}  // namespace maskctl
