#include "maskctl/model/generator.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/features/recover.hpp"
#include "maskctl/model/runtime.hpp"

namespace maskctl::model {
using torch::indexing::Slice;

Generator Generator::load(const std::filesystem::path& dir) {
  Generator g;
  for (const char* f : {"tokenizer.ckpt", "t2m.ckpt", "residual.ckpt"})
    if (!std::filesystem::exists(dir / f)) throw Error({(dir / f).string()}, "model file missing (train it or point --model at a folder that has it)");
  g.tokenizer = load_tokenizer(dir / "tokenizer.ckpt");
  g.masked = load_mask_transformer(dir / "t2m.ckpt");
  g.residual = load_residual_transformer(dir / "residual.ckpt");
  check_transformer_codes(g.masked.meta, g.masked.model->config(), *g.tokenizer.model, dir / "t2m.ckpt");
  check_transformer_codes(g.residual.meta, g.residual.model->config(), *g.tokenizer.model, dir / "residual.ckpt");
  if (std::filesystem::exists(dir / "control.ckpt")) {
    g.regularizer = load_regularizer(dir / "control.ckpt");
    check_regularizer_base(g.regularizer, *g.masked.model, dir / "control.ckpt");
  }
  return g;
}

std::string Generator::check_frames(int frames) const {
  if (frames >= kMinFrames && frames <= max_frames()) return "";
  std::ostringstream why;
  why << "length must be " << kMinFrames << ".." << max_frames() << " frames (" << kMinFrames / kMotionFps << ".."
      << max_frames() / kMotionFps << " s at " << kMotionFps << " fps), found " << frames;
  return why.str();
}

std::string GenerateOptions::Validate() const {
  if (steps < 1 || steps > 1000) return "--steps must be in 1..1000, found " + std::to_string(steps);
  if ((cfg && !std::isfinite(*cfg)) || !std::isfinite(cfg_residual)) return "--cfg must be a finite number";
  if (!(temperature > 0) || !std::isfinite(temperature)) return "--temperature must be a finite number above 0";
  if (!(topk_ratio >= 0 && topk_ratio < 1)) return "--topk-ratio must be in [0, 1)";
  if (residual_layers < -1) return "--residual-layers must be -1 (all) or >= 0";
  return "";
}

std::vector<GeneratedMotion> Generator::generate(const std::vector<GenerateRequest>& reqs, const GenerateOptions& opt) {
  torch::NoGradGuard ng;
  if (auto why = opt.Validate(); !why.empty()) throw Error("generate: " + why);
  if (reqs.empty()) return {};
  ScopedThreadCap cap(int(reqs.size()) <= opt.single_thread_max_batch ? 1 : 0);
  auto& M = masked.model;
  auto& R = residual.model;
  const auto& c = M->config();
  const int64_t B = int64_t(reqs.size()), Q = c.quantizers;
  at::Generator gen = at::detail::createCPUGenerator(opt.seed);
  std::vector<GeneratedMotion> out(reqs.size());
  EncodedPrompts prompts = encode_prompts(masked, reqs);
  for (size_t i = 0; i < reqs.size(); ++i) {
    out[i].prompt = reqs[i].prompt;
    out[i].unknown_words = prompts.unknown_words[i];
    out[i].mapped_words = prompts.mapped_words[i];
    out[i].follows_text = prompts.follows_text[i] != 0;
  }
  // Lengths in tokens: given (frames / kFramesPerToken) or the length head's most likely value.
  std::vector<int64_t> n(static_cast<size_t>(B));
  torch::Tensor len_pred = M->length_logits(prompts.text_c).narrow(1, kMinPredictedTokens, c.max_tokens - kMinPredictedTokens + 1).argmax(1) + kMinPredictedTokens;
  for (int64_t b = 0; b < B; ++b) {
    int f = reqs[size_t(b)].frames;
    n[size_t(b)] = f > 0 ? std::clamp<int64_t>(f / kFramesPerToken, 1, c.max_tokens) : len_pred[b].item<int64_t>();
    out[size_t(b)].tokens = int(n[size_t(b)]);
  }
  UnmaskedTokens u = unmask_tokens(M, prompts, n, opt, gen);
  const int k = top_k_count(opt.topk_ratio, c.codes);
  // Residual layers, one pass each, with CFG.
  torch::Tensor codes = torch::zeros({B, u.ids.size(1), Q}, torch::kLong);
  codes.index_put_({Slice(), Slice(), 0}, u.ids.masked_fill(u.pad, 0));
  fill_residual_layers(R, codes, prompts.words, u.pad, opt.cfg_residual,
                       [&](const torch::Tensor& l) { return sample_tokens(top_k_filter(l, k), opt.temperature, gen); },
                       opt.residual_layers);
  for (int64_t b = 0; b < B; ++b) {
    torch::Tensor cb = codes[b].narrow(0, 0, n[size_t(b)]).unsqueeze(0);
    torch::Tensor feat = tokenizer.norm.denormalise(tokenizer.model->decode(cb));
    auto& g = out[size_t(b)];
    g.codes = cb.squeeze(0);
    g.joints = features::joints_from_tensor(features::recover_joints(feat).squeeze(0));
    fit_output_skeleton(g, opt);
  }
  return out;
}

void fit_output_skeleton(GeneratedMotion& motion, const GenerateOptions& options) {
  motion.raw_joints = motion.joints;
  if (!options.fit_skeleton) return;
  motion.fit = fit_skeleton(motion.raw_joints, options.fit);
  motion.joints = motion.fit->joints;
}

}  // namespace maskctl::model
