#pragma once
// The masked transformer over layer-0 codes and the residual transformer for layers 1..Q-1
// (METHOD.md 2.2-2.4), with the in-project text encoder. Post-LN encoder layers written out
// here (libtorch 1.13's TransformerEncoderLayer has no batch_first / key-padding control we
// need), and the pieces MaskControl needs later are public: the embedding table, the layers
// and the head, so a control branch can add to each layer's output.
#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include "maskctl/model/limits.hpp"

namespace maskctl::model {

struct TransformerConfig {
  int codes = 512;         // K
  int quantizers = 6;      // Q (residual transformer predicts 1..Q-1)
  int d_model = 256;
  int heads = 4;
  int layers = 4;
  int ff = 512;
  double dropout = 0.1;
  int max_tokens = kMaxTokens;
  int vocab = 2;           // words + pad + unknown
  int word_dim = 128;
  nlohmann::json to_json() const;
  static TransformerConfig from_json(const nlohmann::json& j);
  int mask_id() const { return codes; }
  int pad_id() const { return codes + 1; }
};

class TextEncoderImpl : public torch::nn::Module {
 public:
  explicit TextEncoderImpl(const TransformerConfig& c);
  // ids [B, L] (0 = pad) -> [B, d_model]
  torch::Tensor forward(const torch::Tensor& ids);

 private:
  torch::nn::Embedding emb{nullptr};
  torch::nn::GRU gru{nullptr};
  torch::nn::Linear out{nullptr};
};
TORCH_MODULE(TextEncoder);

class EncoderLayerImpl : public torch::nn::Module {
 public:
  EncoderLayerImpl(int d, int heads, int ff, double dropout);
  // x [B, S, d]; pad [B, S] bool (true = ignore as key)
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& pad);

 private:
  int heads_;
  torch::nn::Linear qkv{nullptr}, proj{nullptr}, ff1{nullptr}, ff2{nullptr};
  torch::nn::LayerNorm ln1{nullptr}, ln2{nullptr};
  torch::nn::Dropout drop{nullptr};
};
TORCH_MODULE(EncoderLayer);

torch::Tensor sinusoidal_positions(int n, int d);

class MaskTransformerImpl : public torch::nn::Module {
 public:
  explicit MaskTransformerImpl(const TransformerConfig& c);
  // The text feature of token ids, zeroed where drop[b] is true (classifier-free guidance).
  torch::Tensor text_feature(const torch::Tensor& word_ids, const torch::Tensor& drop);
  torch::Tensor embed(const torch::Tensor& ids);  // [B, N] -> [B, N, d] (no positions)
  // Sequence [text token; embeddings + positions] -> logits [B, N, K].
  torch::Tensor forward_embedded(const torch::Tensor& emb, const torch::Tensor& text, const torch::Tensor& pad);
  torch::Tensor forward(const torch::Tensor& ids, const torch::Tensor& text, const torch::Tensor& pad) {
    return forward_embedded(embed(ids), text, pad);
  }
  torch::Tensor length_logits(const torch::Tensor& text) { return length_head(text); }  // [B, max_tokens+1]
  const TransformerConfig& config() const { return cfg_; }

  TextEncoder text_encoder{nullptr};
  torch::nn::Embedding token_emb{nullptr};
  torch::nn::Linear text_proj{nullptr};
  torch::nn::ModuleList layers{nullptr};
  torch::nn::Sequential head{nullptr};
  torch::nn::Linear length_head{nullptr};
  torch::Tensor positions;

 private:
  TransformerConfig cfg_;
};
TORCH_MODULE(MaskTransformer);

class ResidualTransformerImpl : public torch::nn::Module {
 public:
  explicit ResidualTransformerImpl(const TransformerConfig& c);
  torch::Tensor text_feature(const torch::Tensor& word_ids, const torch::Tensor& drop);
  // codes [B, N, Q] (history layers < q used), q [B] in 1..Q-1 -> logits [B, N, K] for layer q.
  torch::Tensor forward(const torch::Tensor& codes, const torch::Tensor& q, const torch::Tensor& text, const torch::Tensor& pad);
  const TransformerConfig& config() const { return cfg_; }

  TextEncoder text_encoder{nullptr};
  torch::Tensor token_tables;  // [Q, K + 1, d]; row K = pad
  torch::nn::Linear q_proj{nullptr}, text_proj{nullptr};
  torch::nn::ModuleList layers{nullptr};
  torch::nn::Sequential head{nullptr};
  torch::Tensor positions;

 private:
  TransformerConfig cfg_;
};
TORCH_MODULE(ResidualTransformer);

}  // namespace maskctl::model
