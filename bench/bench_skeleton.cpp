// Issue 17's fit target: <= 50 ms per 196-frame motion on the 2 cores. The input is shaped like
// network output: a walking body whose bones change length by a few percent from frame to frame
// (generated motions show 2-4% median, tens of percent on forearms). The closed-form swing pose
// runs beside it as the ratio's reference.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "maskctl/skeleton/skeleton_fit.hpp"

using namespace maskctl;
namespace sj = smpl22;

namespace {

JointPositions noisy_walk(int frames) {
  const double len[22] = {0, 0.1, 0.1, 0.12, 0.4, 0.4, 0.13, 0.4, 0.4, 0.06, 0.14, 0.14, 0.12, 0.08, 0.08, 0.1, 0.12, 0.12, 0.27, 0.27, 0.25, 0.25};
  std::mt19937 rng(3);
  std::normal_distribution<double> stretch(1.0, 0.03);
  JointPositions p = JointPositions::zeros(frames, 22);
  for (int t = 0; t < frames; ++t) {
    const double phase = 2 * M_PI * t / 20.0, yaw = 0.4 + 0.01 * t;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
    Eigen::Vector3d g[22];
    g[0] = Eigen::Vector3d(0.06 * t * std::sin(yaw), 0.93 + 0.02 * std::sin(2 * phase), 0.06 * t * std::cos(yaw));
    for (int j = 1; j < 22; ++j) {
      const Eigen::Vector3d d(sj::kRestDirections[size_t(j)][0], sj::kRestDirections[size_t(j)][1], sj::kRestDirections[size_t(j)][2]);
      const double swing = (j == 4 || j == 7 || j == 19) ? 0.5 * std::sin(phase) : (j == 5 || j == 8 || j == 18) ? -0.5 * std::sin(phase) : 0.1 * std::sin(phase + j);
      const Eigen::Vector3d dl = Eigen::AngleAxisd(swing, Eigen::Vector3d::UnitX()) * d;
      g[j] = g[sj::kParents[size_t(j)]] + R * dl * len[j] * stretch(rng);
    }
    for (int j = 0; j < 22; ++j)
      for (int c = 0; c < 3; ++c) p.at(t, j)[c] = float(g[j][c]);
  }
  return p;
}

void BM_SkeletonFit(benchmark::State& state) {
  const JointPositions p = noisy_walk(int(state.range(0)));
  SkeletonFitOptions o;
  o.threads = int(state.range(1));
  if (state.range(2) > 0) o.max_iterations = int(state.range(2));
  if (state.range(3) > 0) o.derivatives = FitDerivatives::kAutomatic;  // the reference the analytic Jacobians replaced
  SkeletonFitResult r;
  for (auto _ : state) {
    r = fit_skeleton(p, o);
    benchmark::DoNotOptimize(r.joints.xyz.data());
  }
  state.counters["mean_residual_mm"] = r.mean_residual_m * 1e3;
  state.counters["max_residual_mm"] = r.max_residual_m * 1e3;
  state.counters["iterations"] = r.iterations;
}
BENCHMARK(BM_SkeletonFit)
    ->ArgNames({"frames", "threads", "max_iterations", "automatic"})
    ->Args({196, 2, 0, 0})
    ->Args({196, 1, 0, 0})
    ->Args({196, 2, 0, 1})
    ->Args({196, 1, 0, 1})
    ->Args({196, 2, 3, 0})
    ->Args({196, 2, 10, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_SwingPose(benchmark::State& state) {
  const JointPositions p = noisy_walk(int(state.range(0)));
  for (auto _ : state) {
    BodyPose pose = swing_pose(p, estimate_proportions(p));
    JointPositions j = pose_joints(pose);
    benchmark::DoNotOptimize(j.xyz.data());
  }
}
BENCHMARK(BM_SwingPose)->ArgNames({"frames"})->Arg(196)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
