#pragma once
// `maskctl train control`: MaskControl's Logits Regularizer (METHOD.md 4) over a frozen tokenizer
// and masked transformer. Per step: masked tokens as in the base's training (3.1); a control
// mask drawn per sample (1..F controlled frames, then the pelvis, one of the six joints, or
// "cross" pairs over the six); targets = the joints the clip's own codes decode to; the signal
// from the motion the partially masked tokens decode to (masked positions as the mean of
// codebook 0); loss = alpha * CE over every non-pad position + (1 - alpha) * L1 at the
// controlled entries of R(D(softmax(logits) . C0)), through DES. Writes RUN/control.ckpt,
// RUN/control_best.ckpt, RUN/control_log.csv through the shared training loop. In control/
// because the loss decodes through DES (control/des.hpp); the module is model/logits_regularizer.
#include <filesystem>
#include <random>

#include "maskctl/model/logits_regularizer.hpp"
#include "maskctl/model/model_files.hpp"
#include "maskctl/model/token_data.hpp"
#include "maskctl/model/training.hpp"

namespace maskctl::control {

enum class ControlSampling {
  kPelvis,  // the pelvis only (the released checkpoint a = 0.1)
  kMixed,   // per sample: pelvis, one random joint of the six, or cross pairs (a = 0.5)
};

// A control mask [B, F, 22] for clips of `frames[b]` real frames, drawn as METHOD.md 4.3 says.
torch::Tensor sample_control_mask(const std::vector<int64_t>& frames, int64_t F, ControlSampling how, std::mt19937_64& rng);

// One batch's regression set-up, shared by training and `eval regularizer`: goal [B, F, 22, 3] is
// what the clip's own codes (every layer) decode to, current what the partially masked layer-0
// `input` decodes to (masked positions as the mean of codebook 0), mask a control mask drawn
// from rng. Without gradients: the frozen tokenizer only sets the regression's targets.
struct RegularizerTargets {
  torch::Tensor goal, current, mask;
};
RegularizerTargets regularizer_targets(model::LoadedTokenizer& tok, const model::TokenBatch& b, const torch::Tensor& input,
                                       const torch::Tensor& codebook0, ControlSampling sampling, std::mt19937_64& rng);

struct TrainRegularizerJob {
  model::TrainOptions opt;
  std::filesystem::path tokenizer, t2m;  // frozen checkpoints
  double alpha = 0.5;
  ControlSampling sampling = ControlSampling::kMixed;
  double cond_drop = 0.1;
  std::string Validate() const;
  model::TrainingResult Run();
};


}  // namespace maskctl::control
