#include "maskctl/skeleton/motion_export.hpp"

#include <cmath>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/printed.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/core/json_text.hpp"
#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/body_pose.hpp"
#include "maskctl/skeleton/smpl22.hpp"
#include "maskctl/skeleton/smpl_bvh.hpp"

namespace maskctl {

void write_joints_npy(const std::filesystem::path& path, const JointPositions& j) {
  write_npy(path, {j.frames, j.joints, 3}, j.xyz.data());
}

JointPositions read_joints_npy(const std::filesystem::path& path, float fps) {
  NpyArray a = read_npy(path);
  if (a.shape.size() != 3 || a.shape[2] != 3 || a.shape[1] != 22 || a.shape[0] < 1)
    throw Error({path.string()}, "joints array [T,22,3] expected, found shape of rank " + std::to_string(a.shape.size()) +
                                     (a.shape.size() == 3 ? " [" + std::to_string(a.shape[0]) + "," + std::to_string(a.shape[1]) + "," + std::to_string(a.shape[2]) + "]" : ""));
  for (size_t i = 0; i < a.data.size(); ++i) {
    if (!std::isfinite(a.data[i])) throw Error({path.string()}, "joints array holds a non-finite value");
    // Beyond 10 km no motion is meant (and the skeleton fit's solver fails on it).
    if (std::abs(a.data[i]) > 1e4f) {
      throw Error({path.string()}, "joint coordinate " + printed(double(a.data[i]), "%g") + " (frame " +
                                       std::to_string(i / (3 * size_t(smpl22::kJoints))) + ", joint " +
                                       std::to_string(i / 3 % size_t(smpl22::kJoints)) + ") is more than 10 km from the origin: metres expected");
    }
  }
  JointPositions p;
  p.frames = int(a.shape[0]);
  p.joints = 22;
  p.fps = fps;
  p.xyz = std::move(a.data);
  return p;
}

nlohmann::json motion_summary(const JointPositions& j) {
  nlohmann::json s;
  s["frames"] = j.frames;
  s["fps"] = j.fps;
  s["seconds"] = j.frames > 0 ? (j.frames - 1) / j.fps : 0.0;
  double path = 0, ymin = 1e30, ymax = -1e30, head_max = -1e30;
  for (int t = 0; t < j.frames; ++t) {
    if (t > 0) path += std::hypot(j.at(t, 0)[0] - j.at(t - 1, 0)[0], j.at(t, 0)[2] - j.at(t - 1, 0)[2]);
    for (int k = 0; k < j.joints; ++k) ymin = std::min(ymin, double(j.at(t, k)[1])), ymax = std::max(ymax, double(j.at(t, k)[1]));
    if (j.joints > 15) head_max = std::max(head_max, double(j.at(t, 15)[1]));
  }
  s["root_path_m"] = path;
  s["height_range_m"] = {ymin, ymax};
  s["head_max_height_m"] = head_max;
  if (j.frames > 0) {
    s["root_start"] = {j.at(0, 0)[0], j.at(0, 0)[1], j.at(0, 0)[2]};
    s["root_end"] = {j.at(j.frames - 1, 0)[0], j.at(j.frames - 1, 0)[1], j.at(j.frames - 1, 0)[2]};
  }
  return s;
}

nlohmann::json skeleton_fit_json(const SkeletonFitResult& f) {
  nlohmann::json bones;
  for (int j = 1; j < smpl22::kJoints; ++j) bones[std::string(smpl22::kNames[size_t(j)])] = f.pose.body.bone_length(j);
  return {{"mean_residual_m", f.mean_residual_m},
          {"max_residual_m", f.max_residual_m},
          {"worst_joint", std::string(smpl22::kNames[size_t(f.worst_joint)])},
          {"worst_frame", f.worst_frame},
          {"max_residual_bound_m", f.residual_bound.max_m},
          {"max_residual_bound_joints", {std::string(smpl22::kNames[size_t(f.residual_bound.joint)]), std::string(smpl22::kNames[size_t(f.residual_bound.other)])}},
          {"bone_lengths_m", bones},
          {"foot_lock", {{"contacts", f.foot_contacts}, {"locked_frames", f.foot_locked_frames}, {"max_shift_m", f.foot_lock_shift_max_m}}},
          {"iterations", f.iterations},
          {"seconds", f.seconds}};
}

ExportPaths export_motion(const std::filesystem::path& stem, const JointPositions& joints, const nlohmann::json& extra,
                          const SkeletonFitResult* fit) {
  // "" or "out/" would write the hidden files .npy, .bvh and .json.
  if (!stem.has_filename()) throw Error({stem.string()}, "output stem names no file: a stem such as out/walk expected (it writes out/walk.npy, .bvh, .json)");
  ExportPaths p{stem, stem, stem};
  p.npy += ".npy";
  p.bvh += ".bvh";
  p.json += ".json";
  write_joints_npy(p.npy, joints);
  write_bvh(p.bvh, fit ? pose_to_bvh(fit->pose) : smpl_positions_to_bvh(joints));
  nlohmann::json s = motion_summary(joints);
  s["skeleton"] = fit ? "fitted: the npy holds the fitted joints, which the BVH reproduces" : "raw joints; the BVH is their closed-form pose";
  if (fit) s["skeleton_fit"] = skeleton_fit_json(*fit);
  for (auto it = extra.begin(); it != extra.end(); ++it) s[it.key()] = it.value();
  s["files"] = {{"npy", p.npy.filename().string()}, {"bvh", p.bvh.filename().string()}};
  write_text_atomically(p.json, json_text(s) + "\n");
  return p;
}

}  // namespace maskctl
