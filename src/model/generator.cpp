#include "maskctl/model/generator.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>

#include "maskctl/core/error.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/features/recover.hpp"
#include "maskctl/model/runtime.hpp"
#include "maskctl/model/token_data.hpp"

namespace maskctl::model {
using torch::indexing::Slice;

Generator Generator::load(const std::filesystem::path& dir) {
  Generator g;
  for (const char* f : {"tokenizer.ckpt", "t2m.ckpt", "residual.ckpt"})
    if (!std::filesystem::exists(dir / f)) throw Error({(dir / f).string()}, "model file missing (train it or point --model at a folder that has it)");
  g.tokenizer = load_tokenizer(dir / "tokenizer.ckpt");
  g.masked = load_mask_transformer(dir / "t2m.ckpt");
  g.residual = load_residual_transformer(dir / "residual.ckpt");
  const auto& tc = g.tokenizer.model->config();
  const auto& mc = g.masked.model->config();
  if (mc.codes != tc.codes || mc.quantizers != tc.quantizers)
    throw Error({(dir / "t2m.ckpt").string()}, "masked transformer was trained for another tokenizer (codes/quantizers differ)");
  return g;
}

torch::Tensor top_k_filter(const torch::Tensor& logits, int k) {
  auto kth = std::get<0>(logits.topk(k, -1)).narrow(-1, k - 1, 1);
  return logits.masked_fill(logits < kth, -std::numeric_limits<float>::infinity());
}

torch::Tensor guided_logits(MaskTransformer& m, const torch::Tensor& ids, const torch::Tensor& text_c, const torch::Tensor& text_u,
                            const torch::Tensor& pad, double scale) {
  return guided_logits_embedded(m, m->embed(ids), text_c, text_u, pad, scale);
}

torch::Tensor guided_logits_embedded(MaskTransformer& m, const torch::Tensor& emb, const torch::Tensor& text_c,
                                     const torch::Tensor& text_u, const torch::Tensor& pad, double scale) {
  // Scale 1 is the conditional pass alone: skip the unconditional half of the work.
  if (scale == 1.0) return m->forward_embedded(emb, text_c, pad);
  const int64_t B = emb.size(0);
  torch::Tensor both = m->forward_embedded(torch::cat({emb, emb}), torch::cat({text_c, text_u}), torch::cat({pad, pad}));
  torch::Tensor cond = both.narrow(0, 0, B), unc = both.narrow(0, B, B);
  return unc + scale * (cond - unc);
}

void fill_residual_layers(ResidualTransformer& r, torch::Tensor& codes, const torch::Tensor& words, const torch::Tensor& pad,
                          double scale, const std::function<torch::Tensor(const torch::Tensor&)>& pick) {
  const int64_t B = codes.size(0), Q = codes.size(2);
  torch::Tensor keep = torch::zeros({B}, torch::kBool), dropall = torch::ones({B}, torch::kBool);
  torch::Tensor text2 = torch::cat({r->text_feature(words, keep), r->text_feature(words, dropall)});
  torch::Tensor pad2 = torch::cat({pad, pad});
  for (int64_t q = 1; q < Q; ++q) {
    torch::Tensor both = r->forward(torch::cat({codes, codes}), torch::full({2 * B}, q, torch::kLong), text2, pad2);
    torch::Tensor logits = both.narrow(0, B, B) + scale * (both.narrow(0, 0, B) - both.narrow(0, B, B));
    codes.index_put_({Slice(), Slice(), q}, pick(logits).masked_fill(pad, 0));
  }
}

int64_t masked_after(int s, int T, int64_t n) {
  double t = T > 1 ? double(s) / double(T - 1) : 1.0;
  return std::max<int64_t>(1, std::llround(std::cos(M_PI * t / 2) * double(n)));
}

torch::Tensor sample_tokens(const torch::Tensor& logits, double temperature, at::Generator& gen) {
  torch::Tensor p = torch::softmax(logits / std::max(temperature, 1e-6), -1);
  auto shape = p.sizes().vec();
  torch::Tensor flat = p.reshape({-1, shape.back()});
  return torch::multinomial(flat, 1, false, gen).view({shape[0], shape[1]});
}

std::vector<GeneratedMotion> Generator::generate(const std::vector<GenerateRequest>& reqs, const GenerateOptions& opt) {
  torch::NoGradGuard ng;
  if (reqs.empty()) return {};
  ScopedThreadCap cap(int(reqs.size()) <= opt.single_thread_max_batch ? 1 : 0);
  auto& M = masked.model;
  auto& R = residual.model;
  const auto& c = M->config();
  const int64_t B = int64_t(reqs.size()), K = c.codes, Q = c.quantizers;
  at::Generator gen = at::detail::createCPUGenerator(opt.seed);
  std::vector<GeneratedMotion> out(reqs.size());
  std::vector<std::vector<int64_t>> words;
  for (size_t i = 0; i < reqs.size(); ++i) {
    out[i].prompt = reqs[i].prompt;
    words.push_back(masked.vocab.encode(reqs[i].prompt, &out[i].unknown_words));
  }
  torch::Tensor w = pad_words(words);
  torch::Tensor keep = torch::zeros({B}, torch::kBool), dropall = torch::ones({B}, torch::kBool);
  torch::Tensor text_c = M->text_feature(w, keep), text_u = M->text_feature(w, dropall);
  // Lengths in tokens: given (frames / 4) or the length head's most likely value.
  std::vector<int64_t> n(static_cast<size_t>(B));
  torch::Tensor len_pred = M->length_logits(text_c).narrow(1, 6, c.max_tokens - 5).argmax(1) + 6;
  for (int64_t b = 0; b < B; ++b) {
    int f = reqs[size_t(b)].frames;
    n[size_t(b)] = f > 0 ? std::clamp<int64_t>(f / 4, 1, c.max_tokens) : len_pred[b].item<int64_t>();
    out[size_t(b)].tokens = int(n[size_t(b)]);
  }
  const int64_t Mx = *std::max_element(n.begin(), n.end());
  torch::Tensor pad = torch::ones({B, Mx}, torch::kBool);
  for (int64_t b = 0; b < B; ++b) pad[b].narrow(0, 0, n[size_t(b)]).fill_(false);
  torch::Tensor ids = torch::full({B, Mx}, c.mask_id(), torch::kLong).masked_fill(pad, c.pad_id());
  torch::Tensor scores = torch::zeros({B, Mx});
  torch::Tensor lens = torch::tensor(n);
  const int k = std::max(1, int(std::ceil((1.0 - opt.topk_ratio) * double(K))));
  for (int s = 0; s < opt.steps; ++s) {
    // Re-mask the lowest-scoring positions (kept tokens score +inf and stay).
    torch::Tensor n_mask = torch::zeros({B}, torch::kLong);
    for (int64_t b = 0; b < B; ++b) n_mask[b] = masked_after(s, opt.steps, n[size_t(b)]);
    torch::Tensor rank = scores.masked_fill(pad, 1e9).argsort(int64_t(1)).argsort(int64_t(1));
    torch::Tensor is_mask = (rank < n_mask.unsqueeze(1)) & ~pad;
    ids = torch::where(is_mask, torch::full_like(ids, c.mask_id()), ids);
    torch::Tensor logits = guided_logits(M, ids, text_c, text_u, pad, opt.cfg);
    torch::Tensor pred = sample_tokens(top_k_filter(logits, k), opt.temperature, gen);
    ids = torch::where(is_mask, pred, ids);
    torch::Tensor prob = torch::softmax(logits, -1).gather(2, pred.unsqueeze(2)).squeeze(2);
    scores = torch::where(is_mask, prob, torch::full_like(prob, 1e5));
  }
  // Residual layers, one pass each, with CFG.
  torch::Tensor codes = torch::zeros({B, Mx, Q}, torch::kLong);
  codes.index_put_({Slice(), Slice(), 0}, ids.masked_fill(pad, 0));
  fill_residual_layers(R, codes, w, pad, opt.cfg_residual,
                       [&](const torch::Tensor& l) { return sample_tokens(top_k_filter(l, k), opt.temperature, gen); });
  for (int64_t b = 0; b < B; ++b) {
    torch::Tensor cb = codes[b].narrow(0, 0, n[size_t(b)]).unsqueeze(0);
    torch::Tensor feat = tokenizer.norm.denormalise(tokenizer.model->decode(cb));
    auto& g = out[size_t(b)];
    g.codes = cb.squeeze(0);
    g.joints = features::joints_from_tensor(features::recover_joints(feat).squeeze(0));
  }
  return out;
}

}  // namespace maskctl::model
