#pragma once
// `maskctl train tokenizer`: a job struct (Validate, Run) that trains the RVQ tokenizer on
// random windows of the train split, evaluates reconstruction MPJPE on the val split, writes
// RUN/tokenizer.ckpt (latest, resumable), RUN/tokenizer_best.ckpt and RUN/tokenizer_log.csv.
#include <filesystem>
#include <random>
#include <string>

#include "maskctl/model/limits.hpp"
#include "maskctl/model/tokenizer.hpp"
#include "maskctl/model/training.hpp"

namespace maskctl::model {

struct TrainTokenizerJob {
  TrainOptions opt;
  TokenizerConfig cfg;
  int window = 64;
  double joint_weight = 1.0;  // weight of the L1 loss on recovered global joints (metres)
  // Weight of the foot-contact loss: the horizontal speed (m/frame) of the reconstruction's
  // ankles and toes at the frames where the data's contact channels say they are planted.
  double contact_weight = 0.0;
  // Weight of an L1 loss on the normalised root channels that integrate (yaw rate, xz velocity).
  double root_weight = 0.0;
  // Weight of the L1 loss between the reconstruction's bone lengths and the data's (metres).
  double bone_weight = 0.0;
  // With decoder_only: the first half of every batch decodes codes of which this fraction was
  // replaced by random codes (targets unchanged), so the decoder learns to turn the imperfect
  // code sequences a transformer samples into a body, not only the encoder's own.
  double code_noise = 0.0;
  // Start from this checkpoint's weights and configuration (the cfg above is then ignored).
  std::filesystem::path init;
  // Train the decoder alone: encoder and codebooks stay frozen (and in eval mode, so no EMA
  // update and no quantizer dropout), so every clip keeps its codes and transformers trained on
  // the init tokenizer's codes stay valid with the new decoder. Needs `init`.
  bool decoder_only = false;
  std::string Validate() const;
  TrainingResult Run();
};

// Mean horizontal speed (m/frame) of the ankles and toes of `joints` [B, T, 22, 3] (R of `features`) over the
// feature rows of `features` [B, T, 263] (denormalised) whose contact channel is set: the
// foot-contact loss. Zero when no foot is planted.
torch::Tensor planted_foot_speed(const torch::Tensor& joints, const torch::Tensor& features);

// `codes` [B, N, Q] with each entry of the first ceil(B/2) rows replaced, with probability
// `fraction`, by a code drawn uniformly from [0, num_codes); the other rows are unchanged.
torch::Tensor corrupt_codes(const torch::Tensor& codes, double fraction, int64_t num_codes, std::mt19937_64& rng);

// Mean per-joint position error (mm) of reconstructions of up to `max_clips` clips of `split`.
struct MotionData;
struct Normaliser;
double tokenizer_mpjpe_mm(Tokenizer& tok, const MotionData& data, int split, int max_clips, int max_rows = kMaxFrames,
                          std::vector<double>* per_joint = nullptr, double* root_aligned_mm = nullptr);

}  // namespace maskctl::model
