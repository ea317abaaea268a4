// Text-motion metrics against hand computations on tiny embeddings.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "maskctl/core/error.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/eval/text_motion_metrics.hpp"

using namespace maskctl;

TEST(RPrecision, CountsMotionsNearerThanTheMatchByHand) {
  // Texts at 0, 10, 20, 30 on a line; motions at 0.5, 19, 20.2, 5. Distances to the own motion
  // and the motions nearer than it:
  //   text 0: own 0.5, none nearer            -> rank 0
  //   text 1: own 9, motion 3 at 5 is nearer  -> rank 1
  //   text 2: own 0.2, none nearer            -> rank 0
  //   text 3: own 25, motions 1 (11) and 2 (9.8) nearer -> rank 2
  eval::Rows t = {{0}, {10}, {20}, {30}}, m = {{0.5}, {19}, {20.2}, {5}};
  auto r = eval::r_precision(t, m, 3);
  EXPECT_DOUBLE_EQ(r[0], 0.5);
  EXPECT_DOUBLE_EQ(r[1], 0.75);
  EXPECT_DOUBLE_EQ(r[2], 1.0);
  EXPECT_THROW(eval::r_precision(t, {{0}}, 3), Error);
}

TEST(RPrecision, ShuffledPairsOfRandomEmbeddingsScoreChance) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  double top1 = 0, top3 = 0;
  const int reps = 400, B = 32;
  for (int k = 0; k < reps; ++k) {
    eval::Rows t(B, std::vector<double>(8)), m(B, std::vector<double>(8));
    for (int i = 0; i < B; ++i)
      for (int d = 0; d < 8; ++d) t[size_t(i)][size_t(d)] = n(rng), m[size_t(i)][size_t(d)] = n(rng);
    auto r = eval::r_precision(t, m, 3);
    top1 += r[0] / reps, top3 += r[2] / reps;
  }
  EXPECT_NEAR(top1, 1.0 / 32, 0.01);
  EXPECT_NEAR(top3, 3.0 / 32, 0.015);
}

TEST(MatchingDistanceAndDiversity, HandComputedValues) {
  eval::Rows t = {{0, 0}, {1, 1}}, m = {{3, 4}, {1, 2}};
  EXPECT_DOUBLE_EQ(eval::matching_distance(t, m), (5.0 + 1.0) / 2);
  // Diversity pairs row a_k of one shuffle with row b_k of another: for points x_i = i on a line,
  // i and j are uniform and independent, so E|i - j| = (N^2 - 1) / (3N); the mean of 1000 pairs
  // has a standard deviation of about 7.5 around it.
  eval::Rows line;
  for (int i = 0; i < 1000; ++i) line.push_back({double(i)});
  EXPECT_NEAR(eval::diversity(line, 1000, 7), (1000.0 * 1000 - 1) / 3000, 25);
  eval::Rows e = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  EXPECT_THROW(eval::diversity(e, 4, 1), Error);
}

TEST(MeanCi95, MatchesTheFormula) {
  auto r = eval::mean_ci95({1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(r.mean, 2.5);
  EXPECT_NEAR(r.half_width, 1.96 * std::sqrt(1.25) / 2, 1e-12);  // population variance 1.25
}

TEST(FrechetDistance, UnscaledMatchesTheClosedFormForGaussians) {
  // a ~ N(0, 1), b ~ N(2, 3^2) in one dimension: FD = 4 + 1 + 9 - 2 * 3 = 8 (no standardising).
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0, 1);
  eval::Rows a, b;
  for (int i = 0; i < 100000; ++i) a.push_back({n01(rng)}), b.push_back({2 + 3 * n01(rng)});
  EXPECT_NEAR(eval::frechet_distance(a, b, eval::FeatureScaling::kNone), 8.0, 0.15);
}
