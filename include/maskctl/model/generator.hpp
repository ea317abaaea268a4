#pragma once
// Text -> motion with the trained core: MaskGIT unmasking of layer-0 codes with CFG,
// temperature and top-k (METHOD.md 3.2), one pass per residual layer, decoding, R.
// Batched over prompts; the same seed gives bit-identical joints on the same machine.
#include <ATen/core/Generator.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "maskctl/model/model_files.hpp"
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::model {

struct GenerateOptions {
  int steps = 10;
  double cfg = 4.0;
  double cfg_residual = 5.0;
  double temperature = 1.0;
  double topk_ratio = 0.9;  // keep ceil((1 - ratio) * K) logits
  uint64_t seed = 0;
  // Prompts up to this many per call run on one intra-op thread (see ScopedThreadCap); 0 = never
  // cap. Off by default: on an idle machine one prompt is faster on all threads than capped
  // (bench/results/model.md); the cap helps only when other work holds the cores.
  int single_thread_max_batch = 0;
};

struct GenerateRequest {
  std::string prompt;
  int frames = -1;  // -1: the length head chooses
};

struct GeneratedMotion {
  std::string prompt;
  int tokens = 0;
  JointPositions joints;
  torch::Tensor codes;       // [tokens, Q]
  std::vector<std::string> unknown_words;
};

class Generator {
 public:
  // Reads DIR/tokenizer.ckpt, DIR/t2m.ckpt, DIR/residual.ckpt.
  static Generator load(const std::filesystem::path& dir);
  std::vector<GeneratedMotion> generate(const std::vector<GenerateRequest>& reqs, const GenerateOptions& opt);

  LoadedTokenizer tokenizer;
  LoadedMaskTransformer masked;
  LoadedResidualTransformer residual;
};

// Keeps the k largest logits per row, the rest -inf.
torch::Tensor top_k_filter(const torch::Tensor& logits, int k);
// Classifier-free guidance: unc + scale * (cond - unc), the two passes batched together.
torch::Tensor guided_logits(MaskTransformer& m, const torch::Tensor& ids, const torch::Tensor& text_c,
                            const torch::Tensor& text_u, const torch::Tensor& pad, double scale);
// The same from token embeddings [B, N, d] (MaskControl feeds soft embeddings).
torch::Tensor guided_logits_embedded(MaskTransformer& m, const torch::Tensor& emb, const torch::Tensor& text_c,
                                     const torch::Tensor& text_u, const torch::Tensor& pad, double scale);
// Fills layers 1..Q-1 of `codes` [B, N, Q] (layer 0 given), one CFG pass of the residual
// transformer each; `pick` turns a layer's guided logits [B, N, K] into ids [B, N]. Pad
// positions (pad [B, N] true) get code 0.
void fill_residual_layers(ResidualTransformer& r, torch::Tensor& codes, const torch::Tensor& words, const torch::Tensor& pad,
                          double scale, const std::function<torch::Tensor(const torch::Tensor&)>& pick);
// Draws one id per position from softmax(logits / temperature): logits [B, N, K] -> [B, N].
torch::Tensor sample_tokens(const torch::Tensor& logits, double temperature, at::Generator& gen);
// The MaskGIT cosine schedule: tokens (re-)masked in the input of step s of T, for a sequence of
// n tokens: n at s = 0, falling as cos(pi/2 * s/(T-1)), at least 1 (the last step re-predicts the
// least confident token).
int64_t masked_after(int s, int T, int64_t n);

}  // namespace maskctl::model
