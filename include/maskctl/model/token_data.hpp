#pragma once
// Clips as token sequences for the transformers: every clip encoded once by the frozen
// tokenizer, captions as word ids; batches crop to at most max_tokens and pad.
#include <torch/torch.h>

#include <random>
#include <vector>

#include "maskctl/model/motion_data.hpp"
#include "maskctl/model/tokenizer.hpp"
#include "maskctl/model/vocabulary.hpp"

namespace maskctl::model {

struct TokenClip {
  torch::Tensor codes;  // [N, Q] int64
  std::vector<std::vector<int64_t>> captions;
  data::Split split;
};

struct TokenBatch {
  torch::Tensor codes;   // [B, M, Q], pad positions hold 0
  torch::Tensor pad;     // [B, M] bool
  torch::Tensor lengths; // [B] int64 tokens
  torch::Tensor words;   // [B, L] int64, 0 = pad
};

std::vector<TokenClip> encode_clips(Tokenizer& tok, const MotionData& d, const Vocabulary& vocab);

// Pads word-id lists to one [B, L] tensor.
torch::Tensor pad_words(const std::vector<std::vector<int64_t>>& ids);

TokenBatch sample_token_batch(const std::vector<TokenClip>& clips, const std::vector<int>& pool, int batch,
                              int max_tokens, std::mt19937_64& rng);

}  // namespace maskctl::model
