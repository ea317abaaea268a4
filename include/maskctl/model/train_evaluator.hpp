#pragma once
// `maskctl train evaluator`: the contrastive text-motion evaluator (METHOD.md 6.2) on the train
// split only; validation (loss and R-precision top-3 on fixed val batches of 32) picks
// RUN/evaluator_best.ckpt.
#include <string>
#include <vector>

#include "maskctl/model/evaluator.hpp"
#include "maskctl/model/training.hpp"

namespace maskctl::model {

struct TrainEvaluatorJob {
  TrainOptions opt = [] {
    TrainOptions o;
    o.batch = 32;
    o.lr = 2e-4;
    return o;
  }();
  EvaluatorConfig cfg;
  double margin = 10.0;
  std::string Validate() const;
  TrainingResult Run();
};

// One training or validation batch: a random clip of `pool` per row, a random caption of it, and a
// random crop of min(rows, max_rows) rows cut to a multiple of 4 (one unit shorter half the time,
// as Guo et al. crop), features without the foot contacts.
struct EvaluatorBatch {
  torch::Tensor motion, rows, words;  // [B, T, 259], [B], [B, L]
  std::vector<std::string> captions;
};
EvaluatorBatch sample_evaluator_batch(const MotionData& d, const Vocabulary& vocab, const std::vector<int>& pool, int batch,
                                      int max_rows, std::mt19937_64& rng);

}  // namespace maskctl::model
