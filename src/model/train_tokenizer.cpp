#include "maskctl/model/limits.hpp"
#include "maskctl/model/train_tokenizer.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/features/recover.hpp"
#include "maskctl/model/joint_error_sums.hpp"
#include "maskctl/model/training_loop.hpp"
#include "maskctl/model/motion_data.hpp"

namespace maskctl::model {

std::string TrainTokenizerJob::Validate() const {
  std::string e = opt.Validate();
  if (!e.empty()) return e;
  if (window < 8 || window % 4) return "--window must be a multiple of 4, >= 8";
  if (!(joint_weight >= 0)) return "--joint-weight must be >= 0";
  if (cfg.quantizers < 1 || cfg.codes < 2 || cfg.width < 4 || cfg.code_dim < 2) return "tokenizer configuration out of range";
  return "";
}

double tokenizer_mpjpe_mm(Tokenizer& tok, const MotionData& d, int split, int max_clips, int max_rows,
                          std::vector<double>* per_joint, double* root_aligned_mm) {
  torch::NoGradGuard ng;
  bool was = tok->is_training();
  tok->eval();
  JointErrorSums err;
  int used = 0;
  for (const auto& c : d.clips) {
    if (int(c.split) != split || c.rows() < 8) continue;
    if (max_clips > 0 && used >= max_clips) break;
    ++used;
    int rows = std::min(c.rows(), max_rows) / kFramesPerToken * kFramesPerToken;
    torch::Tensor x = c.features.narrow(0, 0, rows).unsqueeze(0);
    torch::Tensor rec = tok->forward(x).recon;
    err.add(features::recover_joints(d.norm.denormalise(x)).squeeze(0), features::recover_joints(d.norm.denormalise(rec)).squeeze(0));
  }
  if (was) tok->train();
  if (err.frames == 0) return std::nan("");
  if (root_aligned_mm) *root_aligned_mm = err.root_aligned_mean_mm();
  if (per_joint)
    for (double v : err.global) per_joint->push_back(1000 * v / double(err.frames));
  return err.mean_mm();
}

TrainingResult TrainTokenizerJob::Run() {
  std::string err = Validate();
  if (!err.empty()) throw Error("train tokenizer: " + err);
  auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(opt.out);
  MotionData d = MotionData::load(opt.data);
  auto pool = d.indices(data::Split::kTrain, window);
  if (!opt.progress) {
  } else {
    std::cerr << "tokenizer: " << pool.size() << " train clips with >= " << window << " rows\n";
  }
  torch::manual_seed(opt.seed);
  Tokenizer tok(cfg);
  torch::optim::AdamW adam(tok->parameters(), torch::optim::AdamWOptions(opt.lr).betas({0.9, 0.99}).weight_decay(0.0));
  TrainingLoop loop;
  loop.name = "tokenizer";
  loop.log_columns = {"recon", "commit", "perplexity0"};
  loop.val_columns = {"val_mpjpe_mm", "val_root_aligned_mm"};
  loop.step = [&](std::mt19937_64& rng) {
    torch::Tensor x = sample_windows(d, pool, opt.batch, window, rng);
    auto out = tok->forward(x);
    using torch::indexing::Slice;
    torch::Tensor rec = torch::smooth_l1_loss(out.recon, x);
    torch::Tensor pos = torch::smooth_l1_loss(out.recon.index({"...", Slice(4, 67)}), x.index({"...", Slice(4, 67)}));
    torch::Tensor loss = rec + 0.5 * pos + 0.02 * out.commit;
    // Feature losses alone let root-velocity errors integrate into metres of drift over a clip;
    // a loss on the recovered global joints (metres) ties the root channels to what MPJPE sees.
    if (joint_weight > 0) {
      torch::Tensor jr = features::recover_joints(d.norm.denormalise(out.recon));
      torch::Tensor jg = features::recover_joints(d.norm.denormalise(x));
      loss = loss + joint_weight * (jr - jg).abs().mean();
    }
    std::ostringstream note;
    note.precision(4);
    note << "ppl0 " << out.perplexity0;
    return StepReport{loss, {rec.item<double>(), out.commit.item<double>(), out.perplexity0}, note.str()};
  };
  loop.validate = [&] {
    double local = 0;
    double v = tokenizer_mpjpe_mm(tok, d, int(data::Split::kVal), 64, kMaxFrames, nullptr, &local);
    return std::vector<double>{v, local};
  };
  loop.meta = [&] {
    return nlohmann::json{{"window", window}, {"joint_weight", joint_weight}, {"mean", d.norm.mean_vector()}, {"std", d.norm.std_vector()}};
  };
  return run_training_loop(opt, cfg.to_json(), *tok, adam, loop, t0);
}

}  // namespace maskctl::model
