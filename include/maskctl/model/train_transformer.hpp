#pragma once
// `maskctl train t2m` (masked transformer over layer-0 codes, METHOD.md 3.1) and
// `maskctl train residual` (layers 1..Q-1, METHOD.md 2.3). Both read the frozen tokenizer,
// encode the dataset once, and write RUN/NAME.ckpt, RUN/NAME_best.ckpt, RUN/NAME_log.csv.
#include <filesystem>
#include <string>

#include "maskctl/model/training.hpp"
#include "maskctl/model/transformer.hpp"

namespace maskctl::model {

struct TrainTransformerJob {
  enum class Kind { kMasked, kResidual };
  Kind kind = Kind::kMasked;
  TrainOptions opt;
  TransformerConfig cfg;
  std::filesystem::path tokenizer;  // tokenizer checkpoint
  double cond_drop = -1;            // default: 0.1 masked, 0.2 residual
  double ce_all_weight = 0.0;       // MaskControl's base: CE on unmasked positions too
  // MoMask trains its transformers with label smoothing 0.1; validation always scores plain CE.
  double label_smoothing = 0.0;
  // Start from this checkpoint of the same kind: its architecture wins over cfg, except
  // cfg.dropout, which is applied (a run that overfits goes on with more dropout). Its
  // vocabulary and code sizes must match the dataset's and the tokenizer's.
  std::filesystem::path init;
  std::string Validate() const;
  TrainingResult Run();
  std::string name() const { return kind == Kind::kMasked ? "t2m" : "residual"; }
};

// Per-position cross-entropy of logits [N, K] against targets [N] with label smoothing eps:
// (1 - eps) * -log p[target] + eps * mean_k(-log p[k]).
torch::Tensor token_cross_entropy(const torch::Tensor& logits, const torch::Tensor& targets, double label_smoothing);

// counts[b] of row b's real positions (pad [B, M] false), drawn uniformly without replacement:
// a [B, M] bool mask. One torch::rand draw of [B, M], so callers keep their RNG order.
torch::Tensor random_positions(const torch::Tensor& pad, const torch::Tensor& counts);

// METHOD.md 3.1 masking of a batch: returns (input ids, target mask) for ids [B, M] with pad.
std::pair<torch::Tensor, torch::Tensor> mask_tokens(const torch::Tensor& ids, const torch::Tensor& pad,
                                                    const torch::Tensor& lengths, int codes, int mask_id);

}  // namespace maskctl::model
