#include "maskctl/model/training.hpp"

#include <csignal>
#include <cmath>
#include <fstream>
#include <sstream>

namespace maskctl::model {

std::string TrainOptions::Validate() const {
  if (data.empty()) return "--data is required";
  if (out.empty()) return "--out is required";
  if (iterations < 1) return "--iterations must be >= 1";
  if (batch < 1 || batch > 4096) return "--batch must be in 1..4096";
  if (!(lr > 0) || lr > 1) return "--lr must be in (0, 1]";
  if (warmup < 0) return "--warmup must be >= 0";
  if (save_every < 1) return "--save-every must be >= 1";
  if (eval_every < 1) return "--eval-every must be >= 1";
  if (log_every < 1) return "--log-every must be >= 1";
  if (!(max_minutes >= 0)) return "--max-minutes must be >= 0 (0: no limit)";
  return "";
}

double learning_rate(const TrainOptions& o, int64_t step) {
  if (step < o.warmup) return o.lr * double(step + 1) / double(o.warmup + 1);
  double t = double(step - o.warmup) / double(std::max<int64_t>(1, o.iterations - o.warmup));
  t = std::min(1.0, t);
  return o.lr * (0.1 + 0.9 * 0.5 * (1 + std::cos(3.14159265358979 * t)));
}

double TrainingResult::last(const std::string& column) const {
  for (size_t k = 0; k < val_columns.size() && k < last_val.size(); ++k)
    if (val_columns[k] == column) return last_val[k];
  return 0;
}

std::string TrainingResult::summary() const {
  std::ostringstream s;
  s << name << ": " << steps << " steps, last loss " << final_loss;
  if (!val_columns.empty()) s << ", best " << val_columns[0] << " " << best_val;
  for (size_t k = 1; k < val_columns.size() && k < last_val.size(); ++k) s << ", " << val_columns[k] << " " << last_val[k];
  s << ", " << seconds << " s";
  if (interrupted) s << " (interrupted, checkpoint saved)";
  return s.str();
}

std::atomic<bool>& stop_requested() {
  static std::atomic<bool> flag{false};
  return flag;
}

static void on_signal(int) { stop_requested() = true; }

void install_stop_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

void append_csv(const std::filesystem::path& path, const std::string& header, const std::string& row) {
  bool fresh = !std::filesystem::exists(path);
  std::ofstream o(path, std::ios::app);
  if (fresh) o << header << "\n";
  o << row << "\n";
}

}  // namespace maskctl::model
