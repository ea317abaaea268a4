#include "maskctl/control/train_regularizer.hpp"

#include <chrono>
#include <iostream>
#include <numeric>
#include <sstream>

#include "maskctl/control/des.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/model/checkpoint.hpp"
#include "maskctl/model/limits.hpp"
#include "maskctl/model/token_data.hpp"
#include "maskctl/model/train_transformer.hpp"
#include "maskctl/model/training_loop.hpp"

namespace maskctl::control {
using torch::indexing::Slice;

torch::Tensor sample_control_mask(const std::vector<int64_t>& frames, int64_t F, ControlSampling how, std::mt19937_64& rng) {
  const int64_t B = int64_t(frames.size());
  torch::Tensor m = torch::zeros({B, F, 22}, torch::kBool);
  auto acc = m.accessor<bool, 3>();
  for (int64_t b = 0; b < B; ++b) {
    const int64_t L = std::clamp<int64_t>(frames[size_t(b)], 1, F);
    const int64_t n = std::uniform_int_distribution<int64_t>(1, L)(rng);
    const int mode = how == ControlSampling::kPelvis ? 0 : std::uniform_int_distribution<int>(0, 2)(rng);
    std::vector<int64_t> order(static_cast<size_t>(L));
    std::iota(order.begin(), order.end(), 0);
    if (mode < 2) {
      const int joint = mode == 0 ? model::kControlJoints[0] : model::kControlJoints[std::uniform_int_distribution<size_t>(0, 5)(rng)];
      std::shuffle(order.begin(), order.end(), rng);
      for (int64_t i = 0; i < n; ++i) acc[b][order[size_t(i)]][joint] = true;
    } else {
      // "cross": n random (frame, joint) pairs over the six joints.
      for (int64_t i = 0; i < n; ++i) {
        const int64_t f = std::uniform_int_distribution<int64_t>(0, L - 1)(rng);
        acc[b][f][model::kControlJoints[std::uniform_int_distribution<size_t>(0, 5)(rng)]] = true;
      }
    }
  }
  return m;
}

std::string TrainRegularizerJob::Validate() const {
  std::string e = opt.Validate();
  if (!e.empty()) return e;
  if (tokenizer.empty() || !std::filesystem::exists(tokenizer)) return "--tokenizer: no such checkpoint: " + tokenizer.string();
  if (t2m.empty() || !std::filesystem::exists(t2m)) return "--t2m: no such checkpoint: " + t2m.string();
  if (!(alpha >= 0 && alpha <= 1)) return "--alpha must be in [0, 1]";
  if (!(cond_drop >= 0 && cond_drop < 1)) return "--cond-drop must be in [0, 1)";
  return "";
}

namespace {

struct RegularizerLosses {
  torch::Tensor total, ce, ls;
};

}  // namespace

RegularizerTargets regularizer_targets(model::LoadedTokenizer& tok, const model::TokenBatch& b, const torch::Tensor& input,
                                       const torch::Tensor& codebook0, ControlSampling sampling, std::mt19937_64& rng) {
  torch::NoGradGuard ng;
  const int64_t codes = codebook0.size(0), B = input.size(0), N = input.size(1);
  RegularizerTargets t;
  // Targets: what the clip's own codes decode to (every layer), so each is reachable.
  t.goal = decode_joints(tok, tok.model->quantizer->embed(b.codes.masked_fill(b.pad.unsqueeze(-1), -1)).transpose(1, 2));
  // Current: the partially masked tokens, masked positions as the mean of codebook 0.
  t.current = decode_joints(tok, model::partial_code_embedding(input, (input < codes) & ~b.pad, codebook0, b.pad));
  std::vector<int64_t> frames;
  for (int64_t i = 0; i < B; ++i) frames.push_back(model::kFramesPerToken * b.lengths[i].item<int64_t>());
  t.mask = sample_control_mask(frames, model::kFramesPerToken * N, sampling, rng);
  return t;
}

model::TrainingResult TrainRegularizerJob::Run() {
  if (std::string err = Validate(); !err.empty()) throw Error("train control: " + err);
  const auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(opt.out);
  model::MotionData d = model::MotionData::load(opt.data);
  model::Vocabulary vocab = model::read_vocabulary(opt.data / "vocab.txt");
  model::LoadedTokenizer tok = model::load_tokenizer(tokenizer);
  model::LoadedMaskTransformer base = model::load_mask_transformer(t2m);
  if (base.vocab.words() != vocab.words()) throw Error({t2m.string(), 0, 0, "vocabulary"}, "the masked transformer's vocabulary is not the dataset's");
  model::check_transformer_codes(base.meta, base.model->config(), *tok.model, t2m);
  tok.model->eval();
  base.model->eval();
  for (auto& p : tok.model->parameters()) p.set_requires_grad(false);
  for (auto& p : base.model->parameters()) p.set_requires_grad(false);
  auto clips = model::encode_clips(tok.model, d, vocab);
  std::vector<int> train, val;
  for (size_t i = 0; i < clips.size(); ++i)
    if (clips[i].split == data::Split::kTrain) train.push_back(int(i));
    else if (clips[i].split == data::Split::kVal) val.push_back(int(i));
  if (train.empty()) throw Error({opt.data.string()}, "no train clips long enough to encode");
  if (val.empty()) val = train;
  model::RegularizerConfig cfg;
  cfg.base = base.model->config();
  const double base_fingerprint = model::parameter_fingerprint(*base.model);
  torch::manual_seed(opt.seed);
  model::LogitsRegularizer reg(cfg);
  reg->init_from(*base.model);
  torch::optim::AdamW adam(reg->parameters(), torch::optim::AdamWOptions(opt.lr).betas({0.9, 0.99}).weight_decay(1e-5));
  const auto& c = cfg.base;
  const torch::Tensor C0 = tok.model->quantizer->codebook(0);
  auto losses = [&](const model::TokenBatch& b, std::mt19937_64& rng, double drop_p) {
    torch::Tensor ids = b.codes.index({Slice(), Slice(), 0}).masked_fill(b.pad, c.pad_id());
    auto [input, target] = model::mask_tokens(ids, b.pad, b.lengths, c.codes, c.mask_id());
    const int64_t B = ids.size(0);
    const auto [goal, current, mask] = regularizer_targets(tok, b, input, C0, sampling, rng);
    torch::Tensor drop = torch::rand({B}) < drop_p;
    torch::Tensor text = base.model->text_feature(b.words, drop);
    torch::Tensor logits = reg->forward_embedded(*base.model, base.model->embed(input), text, b.pad, model::control_signal(goal, mask, current));
    torch::Tensor ce = torch::nn::functional::cross_entropy(logits.reshape({-1, c.codes}), ids.reshape({-1}).clamp_max(c.codes - 1),
                                                            torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kNone));
    torch::Tensor real = (~b.pad).reshape({-1}).to(torch::kFloat);
    RegularizerLosses l;
    l.ce = (ce * real).sum() / real.sum().clamp_min(1);
    torch::Tensor joints = decode_joints(tok, expected_embedding(logits, C0, 1.0, torch::Tensor(), b.pad));
    torch::Tensor m3 = mask.unsqueeze(-1).expand_as(joints).to(torch::kFloat);
    l.ls = ((joints - goal).abs() * m3).sum() / m3.sum().clamp_min(1);
    l.total = alpha * l.ce + (1 - alpha) * l.ls;
    return l;
  };
  model::TrainingLoop loop;
  loop.name = "control";
  loop.log_columns = {"ce", "l1_cm"};
  loop.val_columns = {"val_loss", "val_ce", "val_l1_cm"};
  loop.step = [&](std::mt19937_64& rng) {
    RegularizerLosses l = losses(model::sample_token_batch(clips, train, opt.batch, c.max_tokens, rng), rng, cond_drop);
    const double ce = l.ce.item<double>(), cm = 100 * l.ls.item<double>();
    std::ostringstream note;
    note.precision(4);
    note << "ce " << ce << " l1 " << cm << " cm";
    return model::StepReport{l.total, {ce, cm}, note.str()};
  };
  loop.validate = [&] {
    torch::manual_seed(12345);
    std::mt19937_64 rng(12345);
    double total = 0, ce = 0, cm = 0;
    const int reps = 4;
    for (int k = 0; k < reps; ++k) {
      RegularizerLosses l = losses(model::sample_token_batch(clips, val, opt.batch, c.max_tokens, rng), rng, 0.0);
      total += l.total.item<double>() / reps, ce += l.ce.item<double>() / reps, cm += 100 * l.ls.item<double>() / reps;
    }
    return std::vector<double>{total, ce, cm};
  };
  loop.meta = [&] {
    return nlohmann::json{{"alpha", alpha}, {"sampling", sampling == ControlSampling::kPelvis ? "pelvis" : "mixed"},
                          {"tokenizer", tokenizer.filename().string()}, {"t2m", t2m.filename().string()},
                          {"base_fingerprint", base_fingerprint}};
  };
  std::cerr << "control: " << train.size() << " train / " << val.size() << " val clips encoded\n";
  return model::run_training_loop(opt, cfg.to_json(), *reg, adam, loop, t0);
}

}  // namespace maskctl::control
