#pragma once
// The contrastive text-motion evaluator (METHOD.md 6.2, after Guo et al. 2022), trained in-project
// on the train split: a motion encoder (features without the foot contacts, two stride-2 convs =
// x4 downsampling, then a bidirectional GRU) and a caption encoder (word embeddings learnt here,
// a bidirectional GRU), both to `embed`-d vectors compared by Euclidean distance. Guo's text side
// also reads GloVe vectors and part-of-speech tags; neither is available offline here, so words
// are embedded from the project's own captions only.
//
// Any motion is embedded from its global joints (features::canonicalize + from_joints), so ground
// truth, generated and controlled motions go through exactly the same path.
#include <torch/torch.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "maskctl/model/limits.hpp"
#include "maskctl/model/motion_data.hpp"
#include "maskctl/model/vocabulary.hpp"
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::model {

struct EvaluatorConfig {
  int input_dim = 259;  // the 263-d feature without its 4 foot-contact channels
  int hidden = 256;     // conv width and GRU state per direction
  int embed = 512;
  int word_dim = 128;
  int vocab = 2;
  int max_rows = kMaxFrames;
  nlohmann::json to_json() const;
  static EvaluatorConfig from_json(const nlohmann::json& j);
};

class MotionEncoderImpl : public torch::nn::Module {
 public:
  explicit MotionEncoderImpl(const EvaluatorConfig& c);
  // x [B, T, input_dim] (zero-padded), rows [B] real rows per sample -> [B, embed]
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& rows);

 private:
  torch::nn::Conv1d conv1{nullptr}, conv2{nullptr};
  torch::nn::Dropout drop{nullptr};
  torch::nn::GRU gru{nullptr};
  torch::nn::Sequential out{nullptr};
};
TORCH_MODULE(MotionEncoder);

class CaptionEncoderImpl : public torch::nn::Module {
 public:
  explicit CaptionEncoderImpl(const EvaluatorConfig& c);
  // ids [B, L] (0 = pad) -> [B, embed]
  torch::Tensor forward(const torch::Tensor& ids);

 private:
  torch::nn::Embedding emb{nullptr};
  torch::nn::GRU gru{nullptr};
  torch::nn::Sequential out{nullptr};
};
TORCH_MODULE(CaptionEncoder);

class TextMotionEvaluatorImpl : public torch::nn::Module {
 public:
  explicit TextMotionEvaluatorImpl(const EvaluatorConfig& c);
  const EvaluatorConfig& config() const { return cfg_; }
  MotionEncoder motion{nullptr};
  CaptionEncoder text{nullptr};

 private:
  EvaluatorConfig cfg_;
};
TORCH_MODULE(TextMotionEvaluator);

// Guo et al.'s contrastive loss: matched pairs pulled together (d^2), mismatched pairs pushed
// beyond `margin` (relu(margin - d)^2). Negatives pair each text with the motion `shift` places
// along the batch; a negative whose caption equals the text's own (`same` true) is skipped,
// since this dataset's captions repeat across clips and such a pair is not a mismatch.
torch::Tensor contrastive_loss(const torch::Tensor& text_emb, const torch::Tensor& motion_emb, const torch::Tensor& neg_motion_emb,
                               const torch::Tensor& neg_is_same_caption, double margin);

// Global joints -> the evaluator's input rows [T-1, 259], normalised with `norm`.
torch::Tensor evaluator_input(const JointPositions& joints, const Normaliser& norm);

// Pads inputs (each [rows_i, 259]) to one batch; returns (x [B, maxT, 259], rows [B]).
std::pair<torch::Tensor, torch::Tensor> pad_motion_batch(const std::vector<torch::Tensor>& inputs);
// Pads caption ids to [B, maxL].
torch::Tensor pad_caption_batch(const std::vector<std::vector<int64_t>>& ids);

// Embeddings [B, D] as rows of doubles, for the metrics in eval/text_motion_metrics.
std::vector<std::vector<double>> embedding_rows(const torch::Tensor& e);

struct LoadedEvaluator {
  TextMotionEvaluator model{nullptr};
  Vocabulary vocab;
  Normaliser norm;
  nlohmann::json meta;
  // Embeddings as rows of doubles, for the metrics in eval/text_motion_metrics.
  std::vector<std::vector<double>> embed_motions(const std::vector<JointPositions>& motions);
  std::vector<std::vector<double>> embed_captions(const std::vector<std::string>& captions);
};
LoadedEvaluator load_evaluator(const std::filesystem::path& ckpt);

}  // namespace maskctl::model
