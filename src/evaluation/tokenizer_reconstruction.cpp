#include "maskctl/evaluation/tokenizer_reconstruction.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/evaluation/clip_sampler.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/features/humanml3d.hpp"
#include "maskctl/features/recover.hpp"
#include "maskctl/model/joint_error_sums.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::evaluation {

std::string true_root_name(TrueRoot r) {
  switch (r) {
    case TrueRoot::kNone: return "none";
    case TrueRoot::kYawRate: return "yaw-rate";
    case TrueRoot::kVelocity: return "velocity";
    case TrueRoot::kAll: return "all";
  }
  return "?";
}

std::string TokenizerReconstructionOptions::Validate() const {
  if (split != "train" && split != "val" && split != "test") return "--split must be train, val or test";
  if (max_rows < 2 * model::kFramesPerToken || max_rows % model::kFramesPerToken)
    return "--max-rows must be a multiple of " + std::to_string(model::kFramesPerToken) + ", >= " + std::to_string(2 * model::kFramesPerToken);
  if (quantizers < 0) return "--quantizers must be >= 0 (0 = all)";
  return "";
}

std::string EvalTokenizerJob::Validate() const { return options.Validate(); }

nlohmann::json TokenizerReconstruction::to_json() const {
  nlohmann::json pj = nlohmann::json::object(), pjr = nlohmann::json::object();
  for (int k = 0; k < 22 && size_t(k) < per_joint_mm.size(); ++k) {
    pj[std::string(smpl22::kNames[size_t(k)])] = per_joint_mm[size_t(k)];
    pjr[std::string(smpl22::kNames[size_t(k)])] = per_joint_root_aligned_mm[size_t(k)];
  }
  return {{"clips", clips}, {"frames", frames}, {"mpjpe_mm", mpjpe_mm}, {"root_aligned_mpjpe_mm", root_aligned_mm},
          {"fid_k", fid_k}, {"fid_g", fid_g}, {"foot_skate_ground_truth", foot_skate_gt},
          {"foot_skate_reconstruction", foot_skate_recon}, {"bone_length_change_ground_truth", bone_change_gt},
          {"bone_length_change_reconstruction", bone_change_recon}, {"per_joint_mpjpe_mm", pj},
          {"per_joint_root_aligned_mpjpe_mm", pjr}, {"quantizers_decoded", options.quantizers},
          {"true_root", true_root_name(options.true_root)}, {"seconds", seconds}};
}

std::string TokenizerReconstruction::to_markdown(const std::string& command, const std::string& machine) const {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2);
  o << "# Tokenizer reconstruction quality (" << options.split << " split)\n\n"
    << "Command: `" << command << "`\n\nMachine: " << machine << "\n\n"
    << "This project's tokenizer on this project's data (Bandai Namco Research Motion, built with\n"
    << "`maskctl data build`), first " << options.max_rows << " rows (" << options.max_rows / kMotionFps
    << " s) of each clip; not HumanML3D numbers."
    << (options.quantizers > 0 ? " Decoded from the first " + std::to_string(options.quantizers) + " quantizer layers only." : "")
    << (options.true_root != TrueRoot::kNone ? " Root channels (" + true_root_name(options.true_root) + ") taken from the ground truth." : "")
    << "\n\n"
    << "| metric | value |\n| --- | --- |\n"
    << "| clips | " << clips << " |\n| frames | " << frames << " |\n"
    << "| MPJPE, global (mm) | " << mpjpe_mm << " |\n"
    << "| MPJPE, root-aligned (mm) | " << root_aligned_mm << " |\n"
    << "| FID_k (kinetic) | " << fid_k << " |\n| FID_g (geometric) | " << fid_g << " |\n"
    << "| foot skating, ground truth | " << std::setprecision(4) << foot_skate_gt << " |\n"
    << "| foot skating, reconstruction | " << foot_skate_recon << " |\n"
    << "| largest bone-length change per clip, ground truth | " << bone_change_gt << " |\n"
    << "| largest bone-length change per clip, reconstruction | " << bone_change_recon << " |\n\n" << std::setprecision(1)
    << "| joint | MPJPE global (mm) | root-aligned (mm) |\n| --- | --- | --- |\n";
  for (size_t k = 0; k < per_joint_mm.size(); ++k)
    o << "| " << smpl22::kNames[k] << " | " << per_joint_mm[k] << " | " << per_joint_root_aligned_mm[k] << " |\n";
  return o.str();
}

TokenizerReconstruction evaluate_tokenizer_reconstruction(model::LoadedTokenizer& tok, const model::MotionData& d,
                                                          const TokenizerReconstructionOptions& options) {
  if (auto e = options.Validate(); !e.empty()) throw Error("eval tokenizer: " + e);
  auto t0 = std::chrono::steady_clock::now();
  tok.model->eval();
  const int min_rows = 2 * model::kFramesPerToken;
  auto idx = d.indices(data::split_from_name(options.split), min_rows);
  const int Q = tok.model->config().quantizers;
  if (options.quantizers > Q)
    throw Error("eval tokenizer: --quantizers " + std::to_string(options.quantizers) + " but the tokenizer has " + std::to_string(Q));
  const int keep = options.quantizers == 0 ? Q : options.quantizers;
  if (idx.empty()) throw Error("eval tokenizer: no clips of at least " + std::to_string(min_rows) + " rows in the " + options.split + " split");
  torch::NoGradGuard ng;
  TokenizerReconstruction r;
  r.options = options;
  model::JointErrorSums err;
  eval::PairedMotionFeatures pairs;
  Progress bar("eval tokenizer", int64_t(idx.size()), options.progress);
  for (int i : idx) {
    const auto& c = d.clips[size_t(i)];
    int rows = std::min(c.rows(), options.max_rows) / model::kFramesPerToken * model::kFramesPerToken;
    // The tokenizer normalises with its own statistics; the dataset's features are denormalised
    // with the dataset's, so a tokenizer trained on other data is still evaluated correctly.
    torch::Tensor raw = d.norm.denormalise(c.features.narrow(0, 0, rows)).unsqueeze(0);
    torch::Tensor x = tok.norm.normalise(raw);
    torch::Tensor rec = tok.norm.denormalise(keep == Q ? tok.model->forward(x).recon
                                                       : tok.model->decode(tok.model->encode(x).narrow(2, 0, keep)));
    if (options.true_root != TrueRoot::kNone) {
      const auto [first, count] = options.true_root == TrueRoot::kYawRate    ? std::pair{features::kRootYawRate, 1}
                                  : options.true_root == TrueRoot::kVelocity ? std::pair{features::kRootVelXZ, 2}
                                                                             : std::pair{features::kRootYawRate, features::kRicBegin};
      rec.narrow(-1, first, count).copy_(raw.narrow(-1, first, count));
    }
    torch::Tensor jg = features::recover_joints(raw).squeeze(0), jr = features::recover_joints(rec).squeeze(0);
    err.add(jg, jr);
    ++r.clips;
    const auto truth = features::joints_from_tensor(jg), made = features::joints_from_tensor(jr);
    r.bone_change_gt += eval::max_bone_length_change(truth);
    r.bone_change_recon += eval::max_bone_length_change(made);
    pairs.add(truth, made);
    bar.advance(1);
  }
  bar.finish();
  r.bone_change_gt /= std::max(1, r.clips);
  r.bone_change_recon /= std::max(1, r.clips);
  r.frames = err.frames;
  r.mpjpe_mm = err.mean_mm();
  r.root_aligned_mm = err.root_aligned_mean_mm();
  for (int k = 0; k < 22; ++k) {
    r.per_joint_mm.push_back(1000 * err.global[size_t(k)] / double(r.frames));
    r.per_joint_root_aligned_mm.push_back(1000 * err.root_aligned[size_t(k)] / double(r.frames));
  }
  r.fid_k = pairs.fid_k();
  r.fid_g = pairs.fid_g();
  r.foot_skate_gt = pairs.foot_skate_ref();
  r.foot_skate_recon = pairs.foot_skate_made();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

TokenizerReconstruction EvalTokenizerJob::Run() const {
  if (auto e = Validate(); !e.empty()) throw Error("eval tokenizer: " + e);
  model::LoadedTokenizer tok = model::load_tokenizer(tokenizer);
  model::MotionData d = model::MotionData::load(data);
  return naming_dataset(data, [&] { return evaluate_tokenizer_reconstruction(tok, d, options); });
}

}  // namespace maskctl::evaluation
