#include "maskctl/model/limits.hpp"
#include "maskctl/model/train_tokenizer.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/features/bone_lengths.hpp"
#include "maskctl/features/recover.hpp"
#include "maskctl/model/joint_error_sums.hpp"
#include "maskctl/model/training_loop.hpp"
#include "maskctl/model/model_files.hpp"
#include "maskctl/model/motion_data.hpp"
#include "maskctl/features/humanml3d.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::model {

std::string TrainTokenizerJob::Validate() const {
  std::string e = opt.Validate();
  if (!e.empty()) return e;
  if (window < 8 || window % 4) return "--window must be a multiple of 4, >= 8";
  if (!(joint_weight >= 0)) return "--joint-weight must be >= 0";
  if (!(contact_weight >= 0)) return "--contact-weight must be >= 0";
  if (!(bone_weight >= 0)) return "--bone-weight must be >= 0";
  if (!(root_weight >= 0)) return "--root-weight must be >= 0";
  if (!(code_noise >= 0 && code_noise <= 1)) return "--code-noise must be in [0, 1]";
  if (code_noise > 0 && !decoder_only) return "--code-noise needs --decoder-only (the encoder's own codes are what it corrupts)";
  if (decoder_only && init.empty()) return "--decoder-only needs --init (the tokenizer whose codes stay)";
  if (!init.empty() && !std::filesystem::exists(init)) return "--init: no such checkpoint: " + init.string();
  if (cfg.quantizers < 1 || cfg.quantizers > 64) return "--quantizers must be in 1..64";
  if (cfg.codes < 2 || cfg.codes > 65536) return "--codes must be in 2..65536";
  if (cfg.width < 4 || cfg.width > 4096) return "--width must be in 4..4096";
  if (cfg.code_dim < 2 || cfg.code_dim > 4096) return "--code-dim must be in 2..4096";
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

namespace {

// A decoder trained on other statistics would decode the same codes into other units.
void check_same_normaliser(const Normaliser& a, const Normaliser& b, const std::filesystem::path& init) {
  const double dm = (a.mean - b.mean).abs().max().item<double>(), ds = (a.std - b.std).abs().max().item<double>();
  if (dm > 1e-4 || ds > 1e-4)
    throw Error({init.string(), 0, 0, "mean/std"},
                "this tokenizer was trained on a dataset with other feature statistics (largest difference " +
                    std::to_string(std::max(dm, ds)) + "); --init needs the same built dataset");
}

}  // namespace

torch::Tensor corrupt_codes(const torch::Tensor& codes, double fraction, int64_t num_codes, std::mt19937_64& rng) {
  torch::Tensor out = codes.clone().contiguous();
  const int64_t rows = (out.size(0) + 1) / 2;
  auto* c = out.data_ptr<int64_t>();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int64_t> pick(0, num_codes - 1);
  const int64_t n = rows * out.size(1) * out.size(2);
  for (int64_t i = 0; i < n; ++i)
    if (u(rng) < fraction) c[i] = pick(rng);
  return out;
}

torch::Tensor planted_foot_speed(const torch::Tensor& joints, const torch::Tensor& features) {
  using torch::indexing::Slice;
  static const int64_t feet[4] = {smpl22::kLeftAnkle, smpl22::kLeftFoot, smpl22::kRightAnkle,
                                  smpl22::kRightFoot};
  torch::Tensor idx = torch::tensor(std::vector<int64_t>(feet, feet + 4));
  // Feature row t's contact says the foot is still from frame t to t+1 (R(features) gives T frames).
  torch::Tensor p = joints.index_select(2, idx);                                        // [B, T, 4, 3]
  torch::Tensor v = p.index({Slice(), Slice(1), Slice(), Slice()}) - p.index({Slice(), Slice(0, -1), Slice(), Slice()});
  torch::Tensor speed = (v.index({"...", 0}).square() + v.index({"...", 2}).square() + 1e-10).sqrt();  // [B, T-1, 4]
  torch::Tensor contact =
      features.index({Slice(), Slice(0, -1), Slice(features::kContactBegin, features::kContactBegin + 4)}) > 0.5;
  torch::Tensor n = contact.sum();
  if (n.item<int64_t>() == 0) return speed.sum() * 0.0;
  return (speed * contact.to(speed.dtype())).sum() / n.to(speed.dtype());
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
  Tokenizer tok{nullptr};
  if (init.empty()) {
    tok = Tokenizer(cfg);
  } else {
    LoadedTokenizer start = load_tokenizer(init);
    check_same_normaliser(start.norm, d.norm, init);
    tok = start.model;
  }
  const TokenizerConfig used = tok->config();
  torch::optim::AdamW adam(decoder_only ? tok->decoder_parameters() : tok->parameters(), torch::optim::AdamWOptions(opt.lr).betas({0.9, 0.99}).weight_decay(0.0));
  TrainingLoop loop;
  loop.name = "tokenizer";
  loop.log_columns = {"recon", "commit", "perplexity0"};
  loop.val_columns = {"val_mpjpe_mm", "val_root_aligned_mm"};
  loop.step = [&](std::mt19937_64& rng) {
    torch::Tensor x = sample_windows(d, pool, opt.batch, window, rng);
    Tokenizer::Impl::Out out;
    if (decoder_only) {
      torch::Tensor codes;
      {
        torch::NoGradGuard ng;
        tok->eval();
        codes = tok->encode(x);
        tok->train();
      }
      if (code_noise > 0) codes = corrupt_codes(codes, code_noise, used.codes, rng);
      out = {tok->decode(codes), codes, torch::zeros({}), 0.0};
    } else {
      out = tok->forward(x);
    }
    using torch::indexing::Slice;
    torch::Tensor rec = torch::smooth_l1_loss(out.recon, x);
    torch::Tensor pos = torch::smooth_l1_loss(out.recon.index({"...", Slice(4, 67)}), x.index({"...", Slice(4, 67)}));
    torch::Tensor loss = rec + 0.5 * pos + 0.02 * out.commit;
    // Smooth L1 is quadratic below one standard deviation, so the small root-rate errors that
    // integrate into drift barely pay; an L1 on the integrated channels keeps their gradient whole.
    if (root_weight > 0)
      loss = loss + root_weight * (out.recon.index({"...", Slice(0, features::kRootHeight)}) -
                                   x.index({"...", Slice(0, features::kRootHeight)})).abs().mean();
    // Feature losses alone let root-velocity errors integrate into metres of drift over a clip;
    // a loss on the recovered global joints (metres) ties the root channels to what MPJPE sees.
    if (joint_weight > 0 || contact_weight > 0 || bone_weight > 0) {
      torch::Tensor jr = features::recover_joints(d.norm.denormalise(out.recon)), xd = d.norm.denormalise(x);
      torch::Tensor jx = features::recover_joints(xd);
      if (joint_weight > 0) loss = loss + joint_weight * (jr - jx).abs().mean();
      if (contact_weight > 0) loss = loss + contact_weight * planted_foot_speed(jr, xd);
      // The capture's bones keep their lengths; a decoder that lets them wobble hands the
      // skeleton fit joints it cannot reach (issue 17's fit residual).
      if (bone_weight > 0)
        loss = loss + bone_weight * (features::bone_lengths(jr) - features::bone_lengths(jx)).abs().mean();
    }
    std::ostringstream note;
    note.precision(4);
    if (decoder_only) note << "decoder only";
    else note << "ppl0 " << out.perplexity0;
    return StepReport{loss, {rec.item<double>(), out.commit.item<double>(), out.perplexity0}, note.str()};
  };
  loop.validate = [&] {
    double local = 0;
    double v = tokenizer_mpjpe_mm(tok, d, int(data::Split::kVal), 64, kMaxFrames, nullptr, &local);
    return std::vector<double>{v, local};
  };
  loop.meta = [&] {
    return nlohmann::json{{"window", window}, {"joint_weight", joint_weight}, {"contact_weight", contact_weight},
                          {"bone_weight", bone_weight}, {"code_noise", code_noise}, {"root_weight", root_weight},
                          {"init", init.string()}, {"decoder_only", decoder_only}, {"mean", d.norm.mean_vector()}, {"std", d.norm.std_vector()}};
  };
  return run_training_loop(opt, used.to_json(), *tok, adam, loop, t0);
}

}  // namespace maskctl::model
