#include "maskctl/model/maskgit.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "maskctl/model/token_data.hpp"

namespace maskctl::model {
using torch::indexing::Slice;

EncodedPrompts encode_prompts(LoadedMaskTransformer& masked, const std::vector<GenerateRequest>& reqs) {
  EncodedPrompts p;
  std::vector<std::vector<int64_t>> words;
  p.unknown_words.resize(reqs.size());
  p.mapped_words.resize(reqs.size());
  for (size_t i = 0; i < reqs.size(); ++i) {
    words.push_back(masked.vocab.encode(reqs[i].prompt, &p.unknown_words[i], &p.mapped_words[i]));
    p.follows_text.push_back(std::any_of(words.back().begin(), words.back().end(), [](int64_t id) { return id != Vocabulary::kUnknown; }));
  }
  p.words = pad_words(words);
  const int64_t B = int64_t(reqs.size());
  torch::Tensor keep = torch::zeros({B}, torch::kBool), dropall = torch::ones({B}, torch::kBool);
  p.text_c = masked.model->text_feature(p.words, keep);
  p.text_u = masked.model->text_feature(p.words, dropall);
  return p;
}

int top_k_count(double topk_ratio, int64_t codes) { return std::max(1, int(std::ceil((1.0 - topk_ratio) * double(codes)))); }

UnmaskedTokens unmask_tokens(MaskTransformer& m, const EncodedPrompts& prompts, const std::vector<int64_t>& tokens,
                             const GenerateOptions& opt, at::Generator& gen, const UnmaskingHooks& hooks) {
  const auto& c = m->config();
  const int64_t B = int64_t(tokens.size());
  const int64_t N = *std::max_element(tokens.begin(), tokens.end());
  const int k = top_k_count(opt.topk_ratio, c.codes);
  UnmaskedTokens u;
  u.pad = torch::ones({B, N}, torch::kBool);
  for (int64_t b = 0; b < B; ++b) u.pad[b].narrow(0, 0, tokens[size_t(b)]).fill_(false);
  u.ids = torch::full({B, N}, c.mask_id(), torch::kLong).masked_fill(u.pad, c.pad_id());
  torch::Tensor scores = torch::zeros({B, N});
  for (int s = 0; s < opt.steps; ++s) {
    // Re-mask the lowest-scoring positions (kept tokens score 1e5 and stay; pad never masks).
    torch::Tensor n_mask = torch::zeros({B}, torch::kLong);
    for (int64_t b = 0; b < B; ++b) n_mask[b] = masked_after(s, opt.steps, tokens[size_t(b)]);
    torch::Tensor rank = scores.masked_fill(u.pad, 1e9).argsort(int64_t(1)).argsort(int64_t(1));
    torch::Tensor is_mask = (rank < n_mask.unsqueeze(1)) & ~u.pad;
    u.ids = torch::where(is_mask, torch::full_like(u.ids, c.mask_id()), u.ids);
    torch::Tensor emb = hooks.embed ? hooks.embed(u.ids, is_mask) : m->embed(u.ids);
    u.logits = hooks.forward ? guided_logits_with(hooks.forward, emb, prompts.text_c, prompts.text_u, u.pad, opt.cfg_or(kCfgTextAlone))
                             : guided_logits_embedded(m, emb, prompts.text_c, prompts.text_u, u.pad, opt.cfg_or(kCfgTextAlone));
    if (hooks.logits) hooks.logits(u.logits);
    torch::Tensor pred = sample_tokens(top_k_filter(u.logits, k), opt.temperature, gen);
    u.ids = torch::where(is_mask, pred, u.ids);
    torch::Tensor prob = torch::softmax(u.logits, -1).gather(2, pred.unsqueeze(2)).squeeze(2);
    scores = torch::where(is_mask, prob, torch::full_like(prob, 1e5));
    if (hooks.after_step) hooks.after_step(u.logits);
  }
  return u;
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
  return guided_logits_with([&](const torch::Tensor& e, const torch::Tensor& t, const torch::Tensor& p) { return m->forward_embedded(e, t, p); },
                            emb, text_c, text_u, pad, scale);
}

torch::Tensor guided_logits_with(const EmbeddedForward& forward, const torch::Tensor& emb, const torch::Tensor& text_c,
                                 const torch::Tensor& text_u, const torch::Tensor& pad, double scale) {
  // Scale 1 is the conditional pass alone: skip the unconditional half of the work.
  if (scale == 1.0) return forward(emb, text_c, pad);
  const int64_t B = emb.size(0);
  torch::Tensor both = forward(torch::cat({emb, emb}), torch::cat({text_c, text_u}), torch::cat({pad, pad}));
  torch::Tensor cond = both.narrow(0, 0, B), unc = both.narrow(0, B, B);
  return unc + scale * (cond - unc);
}

void fill_residual_layers(ResidualTransformer& r, torch::Tensor& codes, const torch::Tensor& words, const torch::Tensor& pad,
                          double scale, const std::function<torch::Tensor(const torch::Tensor&)>& pick, int layers) {
  const int64_t B = codes.size(0);
  const int64_t Q = layers < 0 ? codes.size(2) : std::min<int64_t>(codes.size(2), int64_t(layers) + 1);
  if (Q < codes.size(2)) codes.narrow(2, Q, codes.size(2) - Q).fill_(-1);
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

}  // namespace maskctl::model
