#pragma once
// Shared pieces of every training job: options, learning-rate schedule, CSV logs, Ctrl-C.
#include <atomic>
#include <filesystem>
#include <string>

namespace maskctl::model {

struct TrainOptions {
  std::filesystem::path data;      // built dataset folder
  std::filesystem::path out;       // run folder: NAME.ckpt, NAME_log.csv
  int64_t iterations = 4000;
  int batch = 64;
  double lr = 5e-4;
  int warmup = 200;
  uint64_t seed = 1;
  int save_every = 250;
  int eval_every = 250;
  int log_every = 10;              // CSV row every N steps
  double max_minutes = 0;          // stop (with a checkpoint) after this long; 0 = no limit
  bool resume = true;
  bool progress = true;
  std::string Validate() const;    // "" when fine
};

// Linear warm-up, then cosine decay to 10% of the peak.
double learning_rate(const TrainOptions& o, int64_t step);

// Ctrl-C sets this; training loops save a checkpoint and return.
std::atomic<bool>& stop_requested();
void install_stop_handler();

// Appends one CSV row (writing the header first when the file is new).
void append_csv(const std::filesystem::path& path, const std::string& header, const std::string& row);

}  // namespace maskctl::model
