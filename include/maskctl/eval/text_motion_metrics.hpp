#pragma once
// Metrics over the text-motion evaluator's embeddings (METHOD.md 6.2, Guo et al. 2022). Plain
// rows of doubles in and out: no model here, so each is checked against a hand computation.
#include <cstdint>
#include <vector>

namespace maskctl::eval {

using Rows = std::vector<std::vector<double>>;

// For a batch of matched (text[i], motion[i]) pairs: the fraction of texts whose own motion is
// among the k nearest motions (Euclidean), for k = 1..top_k. A motion nearer than the match
// counts against it; an exact tie does not.
std::vector<double> r_precision(const Rows& text, const Rows& motion, int top_k);

// Mean distance between matched text and motion embeddings.
double matching_distance(const Rows& text, const Rows& motion);

// Mean distance of `pairs` random pairs: two draws of `pairs` rows, each without replacement.
// Needs at least `pairs` rows.
double diversity(const Rows& e, int pairs, uint64_t seed);

struct MeanInterval {
  double mean = 0, half_width = 0;  // 95%: 1.96 * std / sqrt(n), std with divisor n (as Guo et al.)
};
MeanInterval mean_ci95(const std::vector<double>& v);

}  // namespace maskctl::eval
