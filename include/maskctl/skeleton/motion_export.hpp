#pragma once
// Writes a generated or converted motion the ways users consume it: .npy [T,22,3] (float32,
// metres, Y up), BVH on the SMPL-like skeleton, and a JSON summary. Each file is atomic. Given
// the skeleton fit behind the joints, the BVH is that fit's pose, so BVH and npy agree exactly;
// without one, the BVH is the closed-form swing pose of the joints (bones of fixed length, so
// it differs from the npy where the joints' bones change length).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "maskctl/skeleton/motion.hpp"
#include "maskctl/skeleton/skeleton_fit.hpp"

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
                          const nlohmann::json& extra = {}, const SkeletonFitResult* fit = nullptr);

// The fit's figures for a JSON report: residual mean and max (m), the worst joint and frame, the
// bone lengths used, iterations, seconds.
nlohmann::json skeleton_fit_json(const SkeletonFitResult& fit);

}  // namespace maskctl
