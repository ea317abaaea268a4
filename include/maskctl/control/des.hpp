#pragma once
// Differentiable Expectation Sampling (METHOD.md 5.1): token logits -> Gumbel-softmax ->
// expectation over codebook 0 -> frozen decoder -> de-normalise -> R -> global joints. Every
// step is a plain libtorch op, so gradients reach the logits (or the embeddings, 5.2).
#include <ATen/core/Generator.h>
#include <torch/torch.h>

#include "maskctl/model/model_files.hpp"

namespace maskctl::control {

// Standard Gumbel noise -log(-log(u)) shaped like `like`, drawn from `gen`.
torch::Tensor gumbel_like(const torch::Tensor& like, at::Generator& gen);

// softmax(logits / tau + gumbel) . codebook: logits [B, N, K], codebook [K, D], gumbel [B, N, K]
// or undefined (no noise), pad [B, N] bool or undefined -> [B, N, D], zero at pad positions.
torch::Tensor expected_embedding(const torch::Tensor& logits, const torch::Tensor& codebook, double tau,
                                 const torch::Tensor& gumbel, const torch::Tensor& pad);

// Latent code vectors [B, N, D] (a sum over quantizer layers) -> joints [B, 4N, 22, 3]: the same
// as recover_joints(denormalise(decode_latent(latent^T))), decoding only the channels R reads.
torch::Tensor decode_joints(model::LoadedTokenizer& tokenizer, const torch::Tensor& latent);

}  // namespace maskctl::control
