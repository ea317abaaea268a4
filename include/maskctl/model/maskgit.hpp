#pragma once
// The one MaskGIT loop (METHOD.md 3.2) that plain and controlled generation both run: prompt
// encoding, the cosine re-masking schedule, classifier-free guidance, top-k sampling, the
// confidence update and the residual layers. Controlled generation (control/) changes the loop
// only through UnmaskingHooks, so the two can never drift apart.
#include <ATen/core/Generator.h>

#include <functional>
#include <string>
#include <vector>

#include "maskctl/model/generate_options.hpp"
#include "maskctl/model/model_files.hpp"

namespace maskctl::model {

struct EncodedPrompts {
  torch::Tensor words;           // [B, W] padded word ids
  torch::Tensor text_c, text_u;  // [B, d] the text feature, and the same with the text dropped (CFG)
  std::vector<std::vector<std::string>> unknown_words;  // per prompt, the words the vocabulary lacks
  std::vector<std::vector<data::WordMapping>> mapped_words;  // per prompt, unknown words WordNet mapped
  std::vector<char> follows_text;  // per prompt, whether any word reached the model (not only padding)
};
EncodedPrompts encode_prompts(LoadedMaskTransformer& masked, const std::vector<GenerateRequest>& reqs);

// The logits the top-k filter keeps: ceil((1 - ratio) * codes), at least 1.
int top_k_count(double topk_ratio, int64_t codes);

struct UnmaskingHooks {
  // The step's input embeddings [B, N, d] from its ids [B, N] and the positions masked at this
  // step [B, N]; unset: the token embeddings of the ids.
  std::function<torch::Tensor(const torch::Tensor& ids, const torch::Tensor& is_mask)> embed;
  // The transformer's pass on embeddings [B', N, d], text [B', d] and pad [B', N] (B' = 2B with
  // CFG: conditional rows, then unconditional); unset: MaskTransformerImpl::forward_embedded.
  // MaskControl's Logits Regularizer steers the logits here.
  std::function<torch::Tensor(const torch::Tensor& emb, const torch::Tensor& text, const torch::Tensor& pad)> forward;
  // Changes the step's guided logits [B, N, K] before tokens are drawn from them.
  std::function<void(torch::Tensor& logits)> logits;
  // After the step's tokens are drawn, with the logits they were drawn from.
  std::function<void(const torch::Tensor& logits)> after_step;
};

struct UnmaskedTokens {
  torch::Tensor ids;     // [B, N] layer-0 codes; pad positions hold the pad id
  torch::Tensor logits;  // [B, N, K] the last step's guided logits (after the logits hook)
  torch::Tensor pad;     // [B, N] true past a sample's length
};

// Unmasks tokens[b] layer-0 codes for sample b (N = the largest) in opt.steps steps, every draw
// from `gen`, in a fixed order: the same inputs and seed give the same codes.
UnmaskedTokens unmask_tokens(MaskTransformer& m, const EncodedPrompts& prompts, const std::vector<int64_t>& tokens,
                             const GenerateOptions& opt, at::Generator& gen, const UnmaskingHooks& hooks = {});

// Keeps the k largest logits per row, the rest -inf.
torch::Tensor top_k_filter(const torch::Tensor& logits, int k);
// Classifier-free guidance: unc + scale * (cond - unc), the two passes batched together.
torch::Tensor guided_logits(MaskTransformer& m, const torch::Tensor& ids, const torch::Tensor& text_c,
                            const torch::Tensor& text_u, const torch::Tensor& pad, double scale);
// The same from token embeddings [B, N, d] (MaskControl feeds soft embeddings).
torch::Tensor guided_logits_embedded(MaskTransformer& m, const torch::Tensor& emb, const torch::Tensor& text_c,
                                     const torch::Tensor& text_u, const torch::Tensor& pad, double scale);
// The same through `forward` (emb, text, pad) -> logits in place of the transformer's own pass.
using EmbeddedForward = std::function<torch::Tensor(const torch::Tensor&, const torch::Tensor&, const torch::Tensor&)>;
torch::Tensor guided_logits_with(const EmbeddedForward& forward, const torch::Tensor& emb, const torch::Tensor& text_c,
                                 const torch::Tensor& text_u, const torch::Tensor& pad, double scale);
// Fills layers 1..Q-1 of `codes` [B, N, Q] (layer 0 given), one CFG pass of the residual
// transformer each; `pick` turns a layer's guided logits [B, N, K] into ids [B, N]. Pad
// positions (pad [B, N] true) get code 0. `layers` >= 0 fills only layers 1..layers and sets the
// rest to -1 (no code: the tokenizer's embedding skips it); -1 fills all.
void fill_residual_layers(ResidualTransformer& r, torch::Tensor& codes, const torch::Tensor& words, const torch::Tensor& pad,
                          double scale, const std::function<torch::Tensor(const torch::Tensor&)>& pick, int layers = -1);
// Draws one id per position from softmax(logits / temperature): logits [B, N, K] -> [B, N].
torch::Tensor sample_tokens(const torch::Tensor& logits, double temperature, at::Generator& gen);
// The MaskGIT cosine schedule: tokens (re-)masked in the input of step s of T, for a sequence of
// n tokens: n at s = 0, falling as cos(pi/2 * s/(T-1)), at least 1 (the last step re-predicts the
// least confident token).
int64_t masked_after(int s, int T, int64_t n);

}  // namespace maskctl::model
