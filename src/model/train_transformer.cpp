#include "maskctl/model/train_transformer.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/model/model_files.hpp"
#include "maskctl/model/token_data.hpp"
#include "maskctl/model/training_loop.hpp"

namespace maskctl::model {
using torch::indexing::Slice;

std::string TrainTransformerJob::Validate() const {
  std::string e = opt.Validate();
  if (!e.empty()) return e;
  if (tokenizer.empty()) return "--tokenizer checkpoint is required";
  if (cfg.heads < 1 || cfg.heads > 64) return "--heads must be in 1..64";  // before the modulo: 0 heads was a SIGFPE
  if (cfg.d_model < 1 || cfg.d_model > 4096) return "--d-model must be in 1..4096";
  if (cfg.d_model % cfg.heads) return "--d-model must be a multiple of --heads";
  if (cfg.ff < 1 || cfg.ff > 65536) return "--ff must be in 1..65536";
  if (cfg.layers < 1 || cfg.layers > 64) return "--layers must be in 1..64";
  if (!(cfg.dropout >= 0 && cfg.dropout < 1)) return "--dropout must be in [0, 1)";
  if (!init.empty() && !std::filesystem::exists(init)) return "--init: no such checkpoint: " + init.string();
  if (!(label_smoothing >= 0 && label_smoothing < 1)) return "--label-smoothing must be in [0, 1)";
  if (cond_drop != -1 && !(cond_drop >= 0 && cond_drop <= 1)) return "--cond-drop must be in [0, 1]";
  return "";
}

torch::Tensor token_cross_entropy(const torch::Tensor& logits, const torch::Tensor& targets, double label_smoothing) {
  return torch::nn::functional::cross_entropy(
      logits, targets, torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kNone).label_smoothing(label_smoothing));
}

torch::Tensor random_positions(const torch::Tensor& pad, const torch::Tensor& counts) {
  // A random permutation per row over real positions: the rank of a uniform score, pads last.
  torch::Tensor score = torch::rand(pad.sizes()).masked_fill(pad, 2.0);
  torch::Tensor rank = score.argsort(int64_t(1)).argsort(int64_t(1));
  return (rank < counts.unsqueeze(1)) & ~pad;
}

std::pair<torch::Tensor, torch::Tensor> mask_tokens(const torch::Tensor& ids, const torch::Tensor& pad,
                                                    const torch::Tensor& lengths, int codes, int mask_id) {
  const int64_t B = ids.size(0), M = ids.size(1);
  torch::Tensor t = torch::rand({B});
  torch::Tensor ratio = torch::cos(t * (M_PI / 2));
  torch::Tensor n_mask = torch::round(lengths.to(torch::kFloat) * ratio).clamp_min(1).to(torch::kLong);
  torch::Tensor target = random_positions(pad, n_mask);
  torch::Tensor u = torch::rand({B, M});
  torch::Tensor random_ids = torch::randint(codes, {B, M}, torch::kLong);
  torch::Tensor input = ids.clone();
  torch::Tensor use_random = target & (u < 0.1);
  torch::Tensor use_mask = target & (u >= 0.1) & (u < 0.1 + 0.9 * 0.88);
  input = torch::where(use_random, random_ids, input);
  input = torch::where(use_mask, torch::full_like(input, mask_id), input);
  return {input, target};
}

namespace {

struct StepOut {
  torch::Tensor loss;
  double accuracy;
};

StepOut masked_step(MaskTransformer& m, const TokenBatch& b, double cond_drop, double ce_all, double smoothing) {
  const auto& c = m->config();
  torch::Tensor ids = b.codes.index({Slice(), Slice(), 0}).masked_fill(b.pad, c.pad_id());
  auto [input, target] = mask_tokens(ids, b.pad, b.lengths, c.codes, c.mask_id());
  torch::Tensor drop = torch::rand({ids.size(0)}) < cond_drop;
  torch::Tensor text = m->text_feature(b.words, drop);
  torch::Tensor logits = m->forward(input, text, b.pad);
  torch::Tensor flat = logits.reshape({-1, c.codes});
  torch::Tensor tgt = ids.reshape({-1}).clamp_max(c.codes - 1);
  torch::Tensor ce = token_cross_entropy(flat, tgt, smoothing);
  torch::Tensor tm = target.reshape({-1}).to(torch::kFloat);
  torch::Tensor loss = (ce * tm).sum() / tm.sum().clamp_min(1);
  if (ce_all > 0) {
    torch::Tensor real = (~b.pad).reshape({-1}).to(torch::kFloat);
    loss = loss + ce_all * (ce * real).sum() / real.sum().clamp_min(1);
  }
  // Length head on the text feature (not dropped, detached: it does not shape the encoder).
  torch::Tensor len_logits = m->length_logits(m->text_feature(b.words, torch::Tensor()).detach());
  loss = loss + 0.1 * torch::nn::functional::cross_entropy(len_logits, b.lengths.clamp_max(c.max_tokens));
  double acc = ((flat.argmax(1) == tgt).to(torch::kFloat) * tm).sum().item<double>() / std::max(1.0, tm.sum().item<double>());
  return {loss, acc};
}

StepOut residual_step(ResidualTransformer& m, const TokenBatch& b, double cond_drop, double smoothing) {
  const auto& c = m->config();
  const int64_t B = b.codes.size(0);
  // q in 1..Q-1 with probability proportional to Q - q (small layers matter most).
  std::vector<double> w;
  for (int q = 1; q < c.quantizers; ++q) w.push_back(double(c.quantizers - q));
  torch::Tensor probs = torch::tensor(w);
  torch::Tensor q = torch::multinomial(probs, B, true) + 1;
  torch::Tensor drop = torch::rand({B}) < cond_drop;
  torch::Tensor text = m->text_feature(b.words, drop);
  torch::Tensor logits = m->forward(b.codes, q, text, b.pad);
  torch::Tensor tgt = b.codes.gather(2, q.view({B, 1, 1}).expand({B, b.codes.size(1), 1})).squeeze(2);
  torch::Tensor ce = token_cross_entropy(logits.reshape({-1, c.codes}), tgt.reshape({-1}).clamp(0, c.codes - 1), smoothing);
  torch::Tensor real = (~b.pad).reshape({-1}).to(torch::kFloat);
  torch::Tensor loss = (ce * real).sum() / real.sum();
  double acc = ((logits.reshape({-1, c.codes}).argmax(1) == tgt.reshape({-1})).to(torch::kFloat) * real).sum().item<double>() / real.sum().item<double>();
  return {loss, acc};
}

// The starting module under --init: the checkpoint's architecture with this run's dropout,
// its parameters copied by name (dropout has none, so every name is found).
template <class Module>
Module with_dropout(const Module& loaded, TransformerConfig c, double dropout) {
  c.dropout = dropout;
  Module m(c);
  torch::NoGradGuard ng;
  auto src = loaded->named_parameters(true);
  for (auto& p : m->named_parameters(true)) p.value().copy_(src[p.key()]);
  auto src_b = loaded->named_buffers(true);
  for (auto& b : m->named_buffers(true)) b.value().copy_(src_b[b.key()]);
  return m;
}

void check_init_matches(const std::filesystem::path& init, const nlohmann::json& meta, const TransformerConfig& c,
                        const Vocabulary& vocab, const TokenizerConfig& tok) {
  if (meta.contains("vocabulary") && meta["vocabulary"].get<std::vector<std::string>>() != vocab.words())
    throw Error({init.string(), 0, 0, "vocabulary"}, "--init's vocabulary differs from the dataset's; it needs the same built dataset");
  if (c.vocab != int(vocab.size()))
    throw Error({init.string(), 0, 0, "config.vocab"}, "--init has a vocabulary of " + std::to_string(c.vocab) + " words, the dataset " +
                                                          std::to_string(vocab.size()));
  if (c.codes != tok.codes || c.quantizers != tok.quantizers)
    throw Error({init.string(), 0, 0, "config"}, "--init has " + std::to_string(c.codes) + " codes x " + std::to_string(c.quantizers) +
                                                      " quantizers, the tokenizer " + std::to_string(tok.codes) + " x " + std::to_string(tok.quantizers));
}

}  // namespace

TrainingResult TrainTransformerJob::Run() {
  std::string err = Validate();
  if (!err.empty()) throw Error("train " + name() + ": " + err);
  auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(opt.out);
  MotionData d = MotionData::load(opt.data);
  Vocabulary vocab = read_vocabulary(opt.data / "vocab.txt");
  LoadedTokenizer tok = load_tokenizer(tokenizer);
  cfg.vocab = vocab.size();
  cfg.codes = tok.model->config().codes;
  cfg.quantizers = tok.model->config().quantizers;
  auto clips = encode_clips(tok.model, d, vocab);
  std::vector<int> train, val;
  for (size_t i = 0; i < clips.size(); ++i) (clips[i].split == data::Split::kTrain ? train : val).push_back(int(i));
  val.erase(std::remove_if(val.begin(), val.end(), [&](int i) { return clips[size_t(i)].split != data::Split::kVal; }), val.end());
  std::cerr << name() << ": " << train.size() << " train / " << val.size() << " val clips encoded, vocabulary " << vocab.size() << "\n";
  if (train.empty()) throw Error({opt.data.string()}, "no train clips long enough to encode");
  if (val.empty()) {
    std::cerr << name() << ": warning: the val split is empty; validating on train clips\n";
    val = train;
  }
  double drop = cond_drop >= 0 ? cond_drop : (kind == Kind::kMasked ? 0.1 : 0.2);
  torch::manual_seed(opt.seed);
  MaskTransformer masked{nullptr};
  ResidualTransformer residual{nullptr};
  torch::nn::Module* module;
  if (init.empty()) {
    if (kind == Kind::kMasked) masked = MaskTransformer(cfg);
    else residual = ResidualTransformer(cfg);
  } else if (kind == Kind::kMasked) {
    LoadedMaskTransformer l = load_mask_transformer(init);
    check_init_matches(init, l.meta, l.model->config(), vocab, tok.model->config());
    masked = with_dropout(l.model, l.model->config(), cfg.dropout);
  } else {
    LoadedResidualTransformer l = load_residual_transformer(init);
    check_init_matches(init, l.meta, l.model->config(), vocab, tok.model->config());
    residual = with_dropout(l.model, l.model->config(), cfg.dropout);
  }
  if (kind == Kind::kMasked) cfg = masked->config(), module = masked.get();
  else cfg = residual->config(), module = residual.get();
  torch::optim::AdamW adam(module->parameters(), torch::optim::AdamWOptions(opt.lr).betas({0.9, 0.99}).weight_decay(1e-5));
  // Validation scores plain cross-entropy (smoothing 0), so runs with and without smoothing compare.
  auto run_step = [&](const TokenBatch& b, double smoothing) {
    return kind == Kind::kMasked ? masked_step(masked, b, drop, ce_all_weight, smoothing) : residual_step(residual, b, drop, smoothing);
  };
  TrainingLoop loop;
  loop.name = name();
  loop.log_columns = {"accuracy"};
  loop.val_columns = {"val_loss", "val_accuracy"};
  loop.step = [&](std::mt19937_64& rng) {
    auto o = run_step(sample_token_batch(clips, train, opt.batch, cfg.max_tokens, rng), label_smoothing);
    std::ostringstream note;
    note.precision(4);
    note << "acc " << o.accuracy;
    return StepReport{o.loss, {o.accuracy}, note.str()};
  };
  loop.validate = [&] {
    // The same fixed batches every time, so validation values compare across steps.
    torch::manual_seed(12345);
    std::mt19937_64 rng(12345);
    double loss = 0, acc = 0;
    const int reps = 8;
    for (int k = 0; k < reps; ++k) {
      auto o = run_step(sample_token_batch(clips, val, opt.batch, cfg.max_tokens, rng), 0.0);
      loss += o.loss.item<double>() / reps;
      acc += o.accuracy / reps;
    }
    return std::vector<double>{loss, acc};
  };
  loop.meta = [&] {
    return nlohmann::json{{"vocabulary", vocab.words()}, {"cond_drop", drop}, {"tokenizer", tokenizer.filename().string()},
                          {"init", init.string()}, {"label_smoothing", label_smoothing},
                          {"code_fingerprint", tok.model->code_fingerprint()}};
  };
  return run_training_loop(opt, cfg.to_json(), *module, adam, loop, t0);
}

}  // namespace maskctl::model
