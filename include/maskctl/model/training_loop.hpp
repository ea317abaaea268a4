#pragma once
// The one training loop every `maskctl train` job runs: resume from RUN/NAME.ckpt, per-step
// randomness derived from (seed, step) so a resumed run repeats the same batches, warm-up +
// cosine learning rate, progress bar with ETA, CSV log, periodic validation with the best
// checkpoint kept as RUN/NAME_best.ckpt, Ctrl-C and --max-minutes stops with a checkpoint.
// A job supplies only what differs: its step, its validation and its metadata.
#include <torch/torch.h>

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "maskctl/model/training.hpp"

namespace maskctl::model {

struct StepReport {
  torch::Tensor loss;              // scalar, with gradient
  std::vector<double> log_values;  // one per TrainingLoop::log_columns
  std::string note;                // progress-bar text after the loss
};

struct TrainingLoop {
  std::string name;                      // checkpoint kind and file stem: RUN/NAME.ckpt
  std::vector<std::string> log_columns;  // extra per-step CSV columns (after loss)
  std::vector<std::string> val_columns;  // validation CSV columns; the first selects the best (lower is better)
  std::function<StepReport(std::mt19937_64& rng)> step;
  std::function<std::vector<double>()> validate;  // runs under NoGradGuard with the module in eval mode
  std::function<nlohmann::json()> meta;           // job-specific metadata stored in each checkpoint
};

TrainingResult run_training_loop(const TrainOptions& opt, const nlohmann::json& config, torch::nn::Module& module,
                             torch::optim::Optimizer& optimizer, const TrainingLoop& loop,
                             std::chrono::steady_clock::time_point started);

}  // namespace maskctl::model
