#include "maskctl/model/evaluate_tokenizer.hpp"

#include <chrono>
#include <cmath>

#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/features/recover.hpp"
#include "maskctl/model/limits.hpp"
#include "maskctl/model/model_files.hpp"
#include "maskctl/model/motion_data.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::model {

std::string EvalTokenizerJob::Validate() const {
  if (split != "train" && split != "val" && split != "test") return "--split must be train, val or test";
  if (max_rows < 8 || max_rows % 4) return "--max-rows must be a multiple of 4, >= 8";
  return "";
}

void JointErrorSums::add(const torch::Tensor& truth, const torch::Tensor& recon) {
  torch::Tensor e = (truth - recon).norm(2, -1).sum(0).contiguous();  // [22]
  torch::Tensor el = ((truth - truth.narrow(1, 0, 1)) - (recon - recon.narrow(1, 0, 1))).norm(2, -1).sum(0).contiguous();
  for (int k = 0; k < 22; ++k) global[size_t(k)] += e[k].item<double>(), root_aligned[size_t(k)] += el[k].item<double>();
  frames += truth.size(0);
}

static double mean_of(const std::vector<double>& sums, int64_t frames) {
  double s = 0;
  for (double v : sums) s += v;
  return frames > 0 ? 1000 * s / double(frames * int64_t(sums.size())) : std::nan("");
}
double JointErrorSums::mean_mm() const { return mean_of(global, frames); }
double JointErrorSums::root_aligned_mean_mm() const { return mean_of(root_aligned, frames); }

nlohmann::json EvalTokenizerJob::Result::to_json() const {
  nlohmann::json pj = nlohmann::json::object(), pjr = nlohmann::json::object();
  for (int k = 0; k < 22 && size_t(k) < per_joint_mm.size(); ++k) {
    pj[std::string(smpl22::kNames[size_t(k)])] = per_joint_mm[size_t(k)];
    pjr[std::string(smpl22::kNames[size_t(k)])] = per_joint_root_aligned_mm[size_t(k)];
  }
  return {{"clips", clips}, {"frames", frames}, {"mpjpe_mm", mpjpe_mm}, {"root_aligned_mpjpe_mm", root_aligned_mm},
          {"fid_k", fid_k}, {"fid_g", fid_g}, {"foot_skate_ground_truth", foot_skate_gt},
          {"foot_skate_reconstruction", foot_skate_recon}, {"per_joint_mpjpe_mm", pj},
          {"per_joint_root_aligned_mpjpe_mm", pjr}, {"seconds", seconds}};
}

EvalTokenizerJob::Result EvalTokenizerJob::Run() const {
  if (auto e = Validate(); !e.empty()) throw Error("eval tokenizer: " + e);
  auto t0 = std::chrono::steady_clock::now();
  LoadedTokenizer tok = load_tokenizer(tokenizer);
  tok.model->eval();
  MotionData d = MotionData::load(data);
  const auto want = data::split_from_name(split);
  auto idx = d.indices(want, 8);
  if (idx.empty()) throw Error({data.string()}, "no clips of at least 8 rows in the " + split + " split");
  torch::NoGradGuard ng;
  Result r;
  JointErrorSums err;
  std::vector<std::vector<double>> kin_gt, kin_rec, geo_gt, geo_rec;
  Progress bar("eval tokenizer", int64_t(idx.size()), true);
  for (int i : idx) {
    const auto& c = d.clips[size_t(i)];
    int rows = std::min(c.rows(), max_rows) / kFramesPerToken * kFramesPerToken;
    // The tokenizer normalises with its own statistics; the dataset's features are denormalised
    // with the dataset's, so a tokenizer trained on other data is still evaluated correctly.
    torch::Tensor raw = d.norm.denormalise(c.features.narrow(0, 0, rows)).unsqueeze(0);
    torch::Tensor rec = tok.norm.denormalise(tok.model->forward(tok.norm.normalise(raw)).recon);
    torch::Tensor jg = features::recover_joints(raw).squeeze(0), jr = features::recover_joints(rec).squeeze(0);
    err.add(jg, jr);
    ++r.clips;
    JointPositions g = features::joints_from_tensor(jg), q = features::joints_from_tensor(jr);
    kin_gt.push_back(eval::kinetic_features(g));
    kin_rec.push_back(eval::kinetic_features(q));
    geo_gt.push_back(eval::geometric_features(g));
    geo_rec.push_back(eval::geometric_features(q));
    r.foot_skate_gt += eval::foot_skating_ratio(g);
    r.foot_skate_recon += eval::foot_skating_ratio(q);
    bar.advance(1);
  }
  bar.finish();
  r.frames = err.frames;
  r.mpjpe_mm = err.mean_mm();
  r.root_aligned_mm = err.root_aligned_mean_mm();
  for (int k = 0; k < 22; ++k) {
    r.per_joint_mm.push_back(1000 * err.global[size_t(k)] / double(r.frames));
    r.per_joint_root_aligned_mm.push_back(1000 * err.root_aligned[size_t(k)] / double(r.frames));
  }
  r.fid_k = eval::frechet_distance(kin_gt, kin_rec);
  r.fid_g = eval::frechet_distance(geo_gt, geo_rec);
  r.foot_skate_gt /= r.clips;
  r.foot_skate_recon /= r.clips;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace maskctl::model
