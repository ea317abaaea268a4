#pragma once
// `maskctl eval tokenizer`: reconstruction quality of a trained tokenizer on a split of the built
// dataset (METHOD.md 6.3): MPJPE in mm (global, and root-aligned: the pelvis subtracted per
// frame, which separates pose error from the drift of the integrated root trajectory),
// per-joint MPJPE, FID_k and FID_g of reconstructions against ground truth, foot skating of both.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "maskctl/model/limits.hpp"

namespace maskctl::model {

// Sums of per-joint position errors over frames (metres): global, and root-aligned (each
// frame's pelvis subtracted from both). Training validation and `eval tokenizer` share it.
struct JointErrorSums {
  std::vector<double> global = std::vector<double>(22, 0.0), root_aligned = std::vector<double>(22, 0.0);
  int64_t frames = 0;
  void add(const torch::Tensor& truth, const torch::Tensor& recon);  // [T, 22, 3] each
  double mean_mm() const;               // over frames and joints
  double root_aligned_mean_mm() const;
};

struct EvalTokenizerJob {
  std::filesystem::path tokenizer;  // checkpoint
  std::filesystem::path data;       // built dataset folder
  std::string split = "test";
  int max_rows = kMaxFrames;        // each clip's first max_rows feature rows (a multiple of kFramesPerToken)
  std::string Validate() const;
  struct Result {
    int clips = 0;
    int64_t frames = 0;
    double mpjpe_mm = 0, root_aligned_mm = 0, fid_k = 0, fid_g = 0;
    double foot_skate_gt = 0, foot_skate_recon = 0;
    std::vector<double> per_joint_mm, per_joint_root_aligned_mm;
    double seconds = 0;
    nlohmann::json to_json() const;
  };
  Result Run() const;
};

}  // namespace maskctl::model
