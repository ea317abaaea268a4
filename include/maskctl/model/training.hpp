#pragma once
// Shared pieces of every training job: options, learning-rate schedule, CSV logs, Ctrl-C.
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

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

// What every training job returns: steps, losses and the last validation, by column name.
struct TrainingResult {
  std::string name;                      // checkpoint kind, e.g. "tokenizer"
  int64_t steps = 0;
  double final_loss = 0, best_val = 0, seconds = 0;
  std::vector<std::string> val_columns;  // the first one selects the best checkpoint
  std::vector<double> last_val;          // empty when no validation ran this run
  bool interrupted = false;
  double last(const std::string& column) const;  // 0 when that column was not validated
  std::string summary() const;                   // the one line `maskctl train` prints
};

// Linear warm-up, then cosine decay to 10% of the peak.
double learning_rate(const TrainOptions& o, int64_t step);

// Ctrl-C sets this; training loops save a checkpoint and return.
std::atomic<bool>& stop_requested();
void install_stop_handler();

// Appends one CSV row (writing the header first when the file is new).
void append_csv(const std::filesystem::path& path, const std::string& header, const std::string& row);

}  // namespace maskctl::model
