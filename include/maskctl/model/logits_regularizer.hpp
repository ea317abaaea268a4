#pragma once
// MaskControl's Logits Regularizer (METHOD.md 4): a trainable copy of the masked transformer's
// layers joined to the frozen base by zero-initialised linear layers, one on the encoded control
// signal at the input and one after every layer, so that at initialisation the logits are the
// base's exactly and training moves them toward tokens whose motion meets the control.
//   x = [text; embeddings] + positions;  x_c = x + [0; zero_in(encode(signal))]
//   copy:  h_i = copy_i(h_{i-1}),  h_0 = x_c
//   base:  b_i = base_i(b_{i-1}) + zero_out_i(h_i),  b_0 = x_c;   logits = base.head(b_L)
// The base is not owned: it stays frozen and is passed to every call.
#include <torch/torch.h>

#include <array>
#include <nlohmann/json.hpp>

#include "maskctl/model/transformer.hpp"

namespace maskctl::model {

// The joints the control signal carries (METHOD.md 4.1): pelvis, feet, head, wrists.
inline constexpr std::array<int, 6> kControlJoints{0, 10, 11, 15, 20, 21};

struct RegularizerConfig {
  TransformerConfig base;  // the masked transformer it steers (its layers are copied)
  int signal_channels = int(kControlJoints.size()) * 6;
  nlohmann::json to_json() const;
  static RegularizerConfig from_json(const nlohmann::json& j);
};

// concat[(target - current) * mask, target * mask] over kControlJoints: targets and current
// [B, F, 22, 3], mask [B, F, 22] bool -> [B, F, 36].
torch::Tensor control_signal(const torch::Tensor& targets, const torch::Tensor& mask, const torch::Tensor& current);

// The latent the control signal's "current" motion is decoded from (METHOD.md 4.1): codebook-0
// rows of the known layer-0 ids [B, N], the codebook's mean where `known` [B, N] is false, zero
// at pad [B, N] -> [B, N, D]. Training and inference build it the same way.
torch::Tensor partial_code_embedding(const torch::Tensor& ids, const torch::Tensor& known, const torch::Tensor& codebook0,
                                     const torch::Tensor& pad);

class LogitsRegularizerImpl : public torch::nn::Module {
 public:
  explicit LogitsRegularizerImpl(const RegularizerConfig& c);
  // Copies the base's layer weights into the trainable copy (done once, before training).
  void init_from(MaskTransformerImpl& base);
  // Signal [B, F, C] at frame rate -> [B, N, d] at token rate (F is padded or cut to 4N).
  torch::Tensor encode_signal(const torch::Tensor& signal, int64_t tokens);
  // The base's logits [B, N, K] with the control added; emb, text, pad as in
  // MaskTransformerImpl::forward_embedded. An undefined signal gives the base's logits, and so
  // does every sample whose `steered` [B] bool (optional) is false: training never showed the
  // branch a signal without a controlled entry, so it has nothing to say about one.
  torch::Tensor forward_embedded(MaskTransformerImpl& base, const torch::Tensor& emb, const torch::Tensor& text, const torch::Tensor& pad,
                                 const torch::Tensor& signal, const torch::Tensor& steered = {});
  // Classifier-free guidance with the steering kept out of it: emb, text, pad hold the guidance's
  // passes over the B samples of `signal`, the conditional pass first (model::guided_logits_with
  // batches them so); each pass gets the base's logits plus the conditional pass's change under
  // the signal, so unc + s (cond - unc) of the result is the base's guided logits plus that one
  // change. With the signal inside both passes (METHOD.md 4.2) guidance multiplies the difference
  // between the branch's answers with and without text by s, and at CFG 4 that undid most of the
  // steering the branch learnt (docs/control.md, "Guidance").
  torch::Tensor forward_outside_guidance(MaskTransformerImpl& base, const torch::Tensor& emb, const torch::Tensor& text,
                                         const torch::Tensor& pad, const torch::Tensor& signal, const torch::Tensor& steered = {});
  const RegularizerConfig& config() const { return cfg_; }

  torch::nn::Sequential signal_encoder{nullptr};
  torch::nn::Linear zero_in{nullptr};
  torch::nn::ModuleList copy{nullptr}, zero_out{nullptr};

 private:
  RegularizerConfig cfg_;
};
TORCH_MODULE(LogitsRegularizer);

}  // namespace maskctl::model
