#include "maskctl/eval/text_motion_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "maskctl/core/error.hpp"

namespace maskctl::eval {

static double distance(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) throw Error("text-motion metrics: embeddings of different sizes");
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(s);
}

std::vector<double> r_precision(const Rows& text, const Rows& motion, int top_k) {
  if (text.size() != motion.size() || text.empty()) throw Error("R-precision: equal, non-empty numbers of texts and motions expected");
  if (top_k < 1) throw Error("R-precision: top_k must be >= 1");
  std::vector<double> hits(size_t(top_k), 0.0);
  for (size_t i = 0; i < text.size(); ++i) {
    const double own = distance(text[i], motion[i]);
    size_t nearer = 0;
    for (size_t j = 0; j < motion.size(); ++j)
      if (j != i && distance(text[i], motion[j]) < own) ++nearer;
    for (size_t k = nearer; k < size_t(top_k); ++k) hits[k] += 1;
  }
  for (double& h : hits) h /= double(text.size());
  return hits;
}

double matching_distance(const Rows& text, const Rows& motion) {
  if (text.size() != motion.size() || text.empty()) throw Error("MM-Dist: equal, non-empty numbers of texts and motions expected");
  double s = 0;
  for (size_t i = 0; i < text.size(); ++i) s += distance(text[i], motion[i]);
  return s / double(text.size());
}

double diversity(const Rows& e, int pairs, uint64_t seed) {
  if (pairs < 1 || e.size() < size_t(pairs))
    throw Error("diversity: " + std::to_string(pairs) + " pairs need at least as many samples, got " + std::to_string(e.size()));
  std::mt19937_64 rng(seed);
  std::vector<size_t> a(e.size()), b(e.size());
  std::iota(a.begin(), a.end(), size_t(0));
  std::iota(b.begin(), b.end(), size_t(0));
  std::shuffle(a.begin(), a.end(), rng);
  std::shuffle(b.begin(), b.end(), rng);
  double s = 0;
  for (int k = 0; k < pairs; ++k) s += distance(e[a[size_t(k)]], e[b[size_t(k)]]);
  return s / pairs;
}

MeanInterval mean_ci95(const std::vector<double>& v) {
  if (v.empty()) throw Error("mean_ci95: no values");
  MeanInterval r;
  for (double x : v) r.mean += x;
  r.mean /= double(v.size());
  double var = 0;
  for (double x : v) var += (x - r.mean) * (x - r.mean);
  var /= double(v.size());
  r.half_width = 1.96 * std::sqrt(var) / std::sqrt(double(v.size()));
  return r;
}

}  // namespace maskctl::eval
