#include "maskctl/model/train_tokenizer.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/features/recover.hpp"
#include "maskctl/model/checkpoint.hpp"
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
  double sum = 0, sum_local = 0;
  int64_t n = 0;
  std::vector<double> pj(22, 0.0);
  int used = 0;
  for (const auto& c : d.clips) {
    if (int(c.split) != split || c.rows() < 8) continue;
    if (max_clips > 0 && used >= max_clips) break;
    ++used;
    int rows = std::min(c.rows(), max_rows) / 4 * 4;
    torch::Tensor x = c.features.narrow(0, 0, rows).unsqueeze(0);
    torch::Tensor rec = tok->forward(x).recon;
    torch::Tensor jg = features::recover_joints(d.norm.denormalise(x));
    torch::Tensor jr = features::recover_joints(d.norm.denormalise(rec));
    torch::Tensor e = (jg - jr).norm(2, -1).squeeze(0);  // [T, 22]
    sum += e.sum().item<double>();
    using torch::indexing::Slice;
    torch::Tensor el = ((jg - jg.index({Slice(), Slice(), Slice(0, 1)})) - (jr - jr.index({Slice(), Slice(), Slice(0, 1)})))
                           .norm(2, -1);
    sum_local += el.sum().item<double>();
    n += e.numel();
    torch::Tensor m = e.sum(0);
    for (int j = 0; j < 22; ++j) pj[size_t(j)] += m[j].item<double>();
  }
  if (was) tok->train();
  if (n == 0) return std::nan("");
  if (root_aligned_mm) *root_aligned_mm = 1000.0 * sum_local / double(n);
  if (per_joint) {
    per_joint->assign(22, 0.0);
    for (int j = 0; j < 22; ++j) (*per_joint)[size_t(j)] = 1000.0 * pj[size_t(j)] / double(n / 22);
  }
  return 1000.0 * sum / double(n);
}

TrainTokenizerJob::Result TrainTokenizerJob::Run() {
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
  const auto ckpt = opt.out / "tokenizer.ckpt", best = opt.out / "tokenizer_best.ckpt", log = opt.out / "tokenizer_log.csv";
  int64_t step = 0;
  double best_val = 1e30;
  if (opt.resume && std::filesystem::exists(ckpt)) {
    auto l = load_checkpoint(ckpt, "tokenizer", cfg.to_json(), *tok, &adam);
    step = l.meta.value("step", int64_t(0));
    best_val = l.meta.value("best_val_mpjpe_mm", 1e30);
    std::cerr << "tokenizer: resumed at step " << step << " from " << ckpt << "\n";
  }
  auto meta = [&](int64_t s) {
    return nlohmann::json{{"config", cfg.to_json()}, {"step", s}, {"best_val_mpjpe_mm", best_val},
                          {"window", window}, {"joint_weight", joint_weight}, {"batch", opt.batch}, {"lr", opt.lr}, {"seed", opt.seed},
                          {"mean", d.norm.mean_vector()}, {"std", d.norm.std_vector()}};
  };
  tok->train();
  Progress bar("train tokenizer", opt.iterations, opt.progress);
  bar.advance(step);
  Result r;
  double ema_loss = 0;
  install_stop_handler();
  while (step < opt.iterations) {
    if (stop_requested()) {
      r.interrupted = true;
      break;
    }
    if (opt.max_minutes > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > opt.max_minutes * 60)
      break;
    // Every step's randomness derives from (seed, step): a resumed run repeats the same batches.
    std::mt19937_64 rng(opt.seed * 0x9E3779B97F4A7C15ull + uint64_t(step));
    torch::manual_seed(opt.seed + uint64_t(step) * 7919);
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
    double lr = learning_rate(opt, step);
    for (auto& g : adam.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
    adam.zero_grad();
    loss.backward();
    adam.step();
    ++step;
    double lv = loss.item<double>();
    ema_loss = step == 1 ? lv : 0.98 * ema_loss + 0.02 * lv;
    r.final_loss = lv;
    std::ostringstream note;
    note.precision(4);
    note << "loss " << ema_loss << " ppl0 " << out.perplexity0;
    bar.advance(1, note.str());
    if (step % opt.log_every == 0 || step == 1) {
      std::ostringstream row;
      row << step << "," << lv << "," << rec.item<double>() << "," << out.commit.item<double>() << "," << lr << "," << out.perplexity0 << ",";
      append_csv(log, "step,loss,recon,commit,lr,perplexity0,val_mpjpe_mm", row.str());
    }
    if (step % opt.eval_every == 0 || step == opt.iterations) {
      double local = 0;
      double v = tokenizer_mpjpe_mm(tok, d, int(data::Split::kVal), 64, 196, nullptr, &local);
      append_csv(log, "step,loss,recon,commit,lr,perplexity0,val_mpjpe_mm", std::to_string(step) + ",,,,,," + std::to_string(v));
      if (v < best_val) {
        best_val = v;
        save_checkpoint(best, "tokenizer", meta(step), *tok);
      }
      std::cerr << "\ntokenizer step " << step << ": val MPJPE " << v << " mm (best " << best_val << "), root-aligned " << local << " mm\n";
    }
    if (step % opt.save_every == 0) save_checkpoint(ckpt, "tokenizer", meta(step), *tok, &adam);
  }
  save_checkpoint(ckpt, "tokenizer", meta(step), *tok, &adam);
  bar.finish();
  r.steps = step;
  r.best_val_mpjpe_mm = best_val;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace maskctl::model
