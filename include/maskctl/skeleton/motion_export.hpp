#pragma once
// Writes a generated or converted motion the ways users consume it: .npy [T,22,3] (float32,
// metres, Y up), BVH on the SMPL-like skeleton, and a JSON summary. Each file is atomic.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "maskctl/skeleton/motion.hpp"

namespace maskctl {

void write_joints_npy(const std::filesystem::path& path, const JointPositions& joints);
JointPositions read_joints_npy(const std::filesystem::path& path, float fps = kMotionFps);

// Length, duration, root path length, height range, foot contact share...
nlohmann::json motion_summary(const JointPositions& joints);

struct ExportPaths {
  std::filesystem::path npy, bvh, json;
};
// Writes STEM.npy, STEM.bvh and STEM.json; `extra` is merged into the JSON summary.
ExportPaths export_motion(const std::filesystem::path& stem, const JointPositions& joints,
                          const nlohmann::json& extra = {});

}  // namespace maskctl
