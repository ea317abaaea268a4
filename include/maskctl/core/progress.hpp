#pragma once
// A progress bar with rate and ETA on stderr. Redraws in place on a terminal; elsewhere (logs,
// CI) prints a line at most every 10 s so logs stay readable.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace maskctl {

class Progress {
 public:
  Progress(std::string label, int64_t total, bool enabled = true);
  ~Progress();
  void advance(int64_t n = 1, const std::string& note = "");
  // Work already done before this run (a resumed job): shown, but not counted in the rate.
  void resume_at(int64_t done);
  void finish(const std::string& note = "");

 private:
  void draw(bool final);
  std::string label_, note_;
  int64_t total_, done_ = 0, resumed_ = 0;
  bool enabled_, tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  std::mutex mu_;
};

std::string format_duration(double seconds);

}  // namespace maskctl
