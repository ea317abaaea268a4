#include "maskctl/core/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace maskctl {

std::string format_duration(double s) {
  if (!(s >= 0) || s > 1e8) return "--:--";
  char buf[32];
  int h = int(s / 3600), m = int(s / 60) % 60, sec = int(s) % 60;
  if (h) std::snprintf(buf, sizeof buf, "%d:%02d:%02d", h, m, sec);
  else std::snprintf(buf, sizeof buf, "%02d:%02d", m, sec);
  return buf;
}

Progress::Progress(std::string label, int64_t total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled), tty_(isatty(2) != 0) {
  start_ = last_ = std::chrono::steady_clock::now();
}

Progress::~Progress() {
  if (!finished_) finish();
}

void Progress::advance(int64_t n, const std::string& note) {
  std::lock_guard<std::mutex> lock(mu_);
  done_ += n;
  if (!note.empty()) note_ = note;
  auto now = std::chrono::steady_clock::now();
  double since = std::chrono::duration<double>(now - last_).count();
  if ((tty_ && since > 0.1) || since > 10.0) {
    last_ = now;
    draw(false);
  }
}

void Progress::resume_at(int64_t done) {
  std::lock_guard<std::mutex> lock(mu_);
  done_ = resumed_ = done;
}

void Progress::finish(const std::string& note) {
  std::lock_guard<std::mutex> lock(mu_);
  if (finished_) return;
  finished_ = true;
  if (!note.empty()) note_ = note;
  draw(true);
}

void Progress::draw(bool final) {
  if (!enabled_) return;
  double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double rate = el > 0 ? double(done_ - resumed_) / el : 0;
  double eta = rate > 0 ? double(total_ - done_) / rate : -1;
  int width = 28;
  int fill = total_ > 0 ? int(double(width) * double(done_) / double(total_)) : 0;
  if (fill > width) fill = width;
  std::string bar(size_t(fill), '#');
  bar += std::string(size_t(width - fill), '.');
  std::fprintf(stderr, "%s%s [%s] %lld/%lld %.1f/s %s %s%s", tty_ ? "\r" : "", label_.c_str(), bar.c_str(),
               (long long)done_, (long long)total_, rate,
               final ? ("in " + format_duration(el)).c_str() : ("ETA " + format_duration(eta)).c_str(),
               note_.c_str(), (final || !tty_) ? "\n" : "\x1b[K");
  std::fflush(stderr);
}

}  // namespace maskctl
