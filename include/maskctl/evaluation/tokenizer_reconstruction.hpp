#pragma once
// Tokenizer reconstruction (METHOD.md 6.3, `maskctl eval tokenizer`): every clip of a split
// through the tokenizer and back: MPJPE in mm (global, and root-aligned: the pelvis subtracted
// per frame, which separates pose error from the drift of the integrated root trajectory),
// per-joint MPJPE, FID_k and FID_g of reconstructions against ground truth, foot skating of both.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "maskctl/model/limits.hpp"
#include "maskctl/model/model_files.hpp"
#include "maskctl/model/motion_data.hpp"

namespace maskctl::evaluation {

// Which root channels of the reconstruction are replaced by the ground truth's before the joints
// are recovered: how much of the global error is root drift, and which part of the root carries it.
enum class TrueRoot {
  kNone,
  kYawRate,   // channel 0: the heading, integrated
  kVelocity,  // channels 1-2: the xz velocity in the body's frame, integrated
  kAll,       // channels 0-3 (with the height)
};

std::string true_root_name(TrueRoot r);  // as `eval tokenizer --true-root` spells it

struct TokenizerReconstructionOptions {
  std::string split = "test";
  int max_rows = model::kMaxFrames;  // each clip's first max_rows feature rows (a multiple of kFramesPerToken)
  // Quantizer layers decoded: 0 = all; q keeps layers 0..q-1 (what generation with q-1 residual
  // layers can reach at best).
  int quantizers = 0;
  TrueRoot true_root = TrueRoot::kNone;
  bool progress = true;
  std::string Validate() const;
};

struct TokenizerReconstruction {
  TokenizerReconstructionOptions options;
  int clips = 0;
  int64_t frames = 0;
  double mpjpe_mm = 0, root_aligned_mm = 0, fid_k = 0, fid_g = 0;
  double foot_skate_gt = 0, foot_skate_recon = 0;
  // Bodies: each clip's largest bone-length change from its median (eval::max_bone_length_change),
  // mean over clips. What the decoder hands the skeleton fit; the capture's own sits near 0.
  double bone_change_gt = 0, bone_change_recon = 0;
  std::vector<double> per_joint_mm, per_joint_root_aligned_mm;
  double seconds = 0;
  nlohmann::json to_json() const;
  std::string to_markdown(const std::string& command, const std::string& machine) const;
};

TokenizerReconstruction evaluate_tokenizer_reconstruction(model::LoadedTokenizer& tokenizer, const model::MotionData& data,
                                                          const TokenizerReconstructionOptions& options);

// The job behind the CLI: loads the checkpoint and the dataset, then runs the protocol.
struct EvalTokenizerJob {
  std::filesystem::path tokenizer;  // checkpoint
  std::filesystem::path data;       // built dataset folder
  TokenizerReconstructionOptions options;
  std::string Validate() const;
  TokenizerReconstruction Run() const;
};

}  // namespace maskctl::evaluation
