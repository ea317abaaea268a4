#pragma once
// Residual-VQ tokenizer (METHOD.md 2.1): conv encoder (x4 down), residual quantizer with EMA
// codebooks, dead-code reset and quantizer dropout, conv decoder (x4 up). The decoder and
// codebook 0 also serve the control optimiser, so every piece is a plain differentiable op.
#include <torch/torch.h>

#include <nlohmann/json.hpp>

namespace maskctl::model {

struct TokenizerConfig {
  int input_dim = 263;
  int width = 128;       // conv channels W
  int code_dim = 128;    // D
  int codes = 512;       // K per quantizer layer
  int quantizers = 6;    // Q
  double dropout = 0.2;  // inside Resnet1D blocks
  double quantizer_dropout = 0.2;
  double ema_decay = 0.99;
  nlohmann::json to_json() const;
  static TokenizerConfig from_json(const nlohmann::json& j);
};

class ResBlockImpl : public torch::nn::Module {
 public:
  ResBlockImpl(int width, int dilation, double dropout);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv1d c1{nullptr}, c2{nullptr};
  torch::nn::Dropout drop{nullptr};
};
TORCH_MODULE(ResBlock);

class Resnet1DImpl : public torch::nn::Module {
 public:
  Resnet1DImpl(int width, double dropout);
  torch::Tensor forward(torch::Tensor x);

 private:
  torch::nn::ModuleList blocks;
};
TORCH_MODULE(Resnet1D);

class ResidualVQImpl : public torch::nn::Module {
 public:
  explicit ResidualVQImpl(const TokenizerConfig& c);
  struct Out {
    torch::Tensor quantized;  // [B, D, N], straight-through
    torch::Tensor codes;      // [B, N, Q] int64 (-1 for dropped layers)
    torch::Tensor commit;     // scalar
    double perplexity0 = 0;   // of layer 0 in this batch
  };
  // z: [B, D, N]. In training, updates the EMA codebooks and applies quantizer dropout.
  Out forward(const torch::Tensor& z);
  // codes [B, N, q<=Q] -> sum of code vectors [B, D, N]; code -1 contributes nothing.
  torch::Tensor embed(const torch::Tensor& codes) const;
  torch::Tensor codebook(int layer) const { return codebooks[layer]; }  // [K, D]
  int layers() const { return cfg_.quantizers; }

 private:
  TokenizerConfig cfg_;
  torch::Tensor codebooks, ema_count, ema_sum, initialised;
};
TORCH_MODULE(ResidualVQ);

class TokenizerImpl : public torch::nn::Module {
 public:
  explicit TokenizerImpl(const TokenizerConfig& c);
  torch::Tensor encode_latent(const torch::Tensor& x);   // [B, T, 263] -> [B, D, T/4]
  torch::Tensor decode_latent(const torch::Tensor& z);   // [B, D, N] -> [B, 4N, 263]
  // The first `channels` feature channels alone: [B, D, N] -> [B, 4N, channels], equal to
  // decode_latent(z).narrow(2, 0, channels). Control decodes only what R reads (channels 0..66,
  // features/recover.hpp) hundreds of times a sample; the output layer's 263 rows were a quarter
  // of the decoder's arithmetic, forward and backward.
  torch::Tensor decode_latent_channels(const torch::Tensor& z, int64_t channels);
  struct Out {
    torch::Tensor recon, codes, commit;
    double perplexity0;
  };
  Out forward(const torch::Tensor& x);                    // x [B, T, 263] normalised, T % 4 == 0
  torch::Tensor encode(const torch::Tensor& x);           // -> codes [B, T/4, Q]
  torch::Tensor decode(const torch::Tensor& codes);       // codes [B, N, q] -> [B, 4N, 263]
  const TokenizerConfig& config() const { return cfg_; }
  std::vector<torch::Tensor> decoder_parameters() const { return decoder->parameters(); }
  // What fixes the meaning of every code: the encoder and the codebooks (a decoder-only fine-tune
  // keeps it). Transformers record it, so a model folder whose tokenizer assigns other codes is
  // refused instead of decoding garbage (model_files.hpp, check_transformer_codes).
  double code_fingerprint() const;
  ResidualVQ quantizer{nullptr};

 private:
  TokenizerConfig cfg_;
  torch::nn::Sequential encoder{nullptr}, decoder{nullptr};
};
TORCH_MODULE(Tokenizer);

}  // namespace maskctl::model
