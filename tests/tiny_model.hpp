#pragma once
// The masked motion core at tiny sizes with random weights, for tests that need a whole model
// (tokenizer, masked and residual transformer) in milliseconds.
#include "maskctl/model/evaluator.hpp"
#include "maskctl/model/generator.hpp"

namespace maskctl::test {

model::TokenizerConfig tiny_tokenizer();
model::TransformerConfig tiny_transformer(int vocab);
// Smooth, non-trivial motion features [B, T, 263].
torch::Tensor smooth_features(int64_t B, int64_t T);
// Vocabulary "a person walks forward runs"; codebooks filled by one pass over smooth features.
model::Generator tiny_generator();
// A random text-motion evaluator over the same vocabulary (hidden 16, embeddings 8).
model::LoadedEvaluator tiny_evaluator();

}  // namespace maskctl::test
