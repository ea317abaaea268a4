#pragma once
// The masked motion core at tiny sizes with random weights, for tests that need a whole model
// (tokenizer, masked and residual transformer) in milliseconds.
#include "maskctl/model/evaluator.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/model/train_tokenizer.hpp"

#include <filesystem>

namespace maskctl::test {

model::TokenizerConfig tiny_tokenizer();
model::TransformerConfig tiny_transformer(int vocab);
// Smooth, non-trivial motion features [B, T, 263].
torch::Tensor smooth_features(int64_t B, int64_t T);
// Vocabulary "a person walks forward runs"; codebooks filled by one pass over smooth features.
model::Generator tiny_generator();
// A random text-motion evaluator over the same vocabulary (hidden 16, embeddings 8).
model::LoadedEvaluator tiny_evaluator();
// A zero-initialised Logits Regularizer over g's masked transformer (its copy: the base's layers).
model::LogitsRegularizer tiny_regularizer(model::Generator& g);
// The data's sample clips built into dir/built (the caption tables of data/captions); returns it.
std::filesystem::path build_sample_dataset(const std::filesystem::path& dir);
// A tiny tokenizer's training job on `data` into `out`: batch 4, window 16, no progress bar.
model::TrainTokenizerJob tiny_tokenizer_job(const std::filesystem::path& data, const std::filesystem::path& out, int iterations);

}  // namespace maskctl::test
