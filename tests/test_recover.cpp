#include <gtest/gtest.h>

#include "maskctl/core/error.hpp"
#include "maskctl/features/humanml3d.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/features/recover.hpp"
#include "maskctl/features/recover_cpu.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "test_util.hpp"

using namespace maskctl;

static torch::Tensor feats(const JointPositions& canonical) {
  auto f = features::from_joints(canonical);
  return torch::from_blob(f.data(), {canonical.frames - 1, 263}, torch::kFloat32).clone();
}

TEST(Recover, RealClipsWithin1mmBatched) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data";
  std::vector<torch::Tensor> fs;
  std::vector<JointPositions> js;
  for (const char* c : {"dataset-2_walk-turn-left_normal_001.bvh", "dataset-1_run_tired_001.bvh", "dataset-1_kick_normal_001.bvh"}) {
    js.push_back(features::canonicalize(bvh_file_to_smpl22(dir / c, bandai_namco_map())));
    fs.push_back(feats(js.back()));
  }
  int64_t T = 60;
  std::vector<torch::Tensor> cut;
  for (auto& f : fs) cut.push_back(f.narrow(0, 0, T));
  torch::Tensor out = features::recover_joints(torch::stack(cut));
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{3, T, 22, 3}));
  for (int b = 0; b < 3; ++b) {
    auto ref = torch::from_blob(js[size_t(b)].xyz.data(), {js[size_t(b)].frames, 22, 3}).narrow(0, 0, T);
    EXPECT_LT((out[b] - ref).abs().max().item<float>(), 1e-3f);
  }
}

TEST(Recover, HalfTurn) {
  JointPositions c = features::canonicalize(test::synthetic_turn(150, M_PI));
  auto out = features::recover_joints(feats(c));
  auto ref = torch::from_blob(c.xyz.data(), {c.frames, 22, 3}).narrow(0, 0, c.frames - 1);
  EXPECT_LT((out - ref).abs().max().item<float>(), 1e-3f);
}

TEST(Recover, ParityWithCpuBackend) {
  torch::manual_seed(3);
  torch::Tensor f = torch::randn({40, 263}) * 0.1;
  auto cpu = features::recover_joints_cpu(f.contiguous().data_ptr<float>(), 40);
  auto t = features::recover_joints(f);
  auto ref = torch::from_blob(cpu.xyz.data(), {40, 22, 3});
  EXPECT_LT((t - ref).abs().max().item<float>(), 1e-4f);
}

// The fused kernel (the default) against the libtorch graph: values, and gradients under a random
// upstream gradient, on a long turning motion where the yaw and the root path wind up.
TEST(Recover, FusedMatchesTheLibtorchReferenceInValuesAndGradients) {
  torch::manual_seed(5);
  const torch::Tensor f0 = torch::randn({2, 150, 263}, torch::kFloat64) * 0.3;
  const torch::Tensor up = torch::randn({2, 150, 22, 3}, torch::kFloat64);
  auto run = [&](features::RecoverBackend b) {
    torch::Tensor f = f0.clone().requires_grad_(true);
    torch::Tensor j = features::recover_joints(f, b);
    (j * up).sum().backward();
    return std::make_pair(j.detach(), f.grad());
  };
  const auto fused = run(features::RecoverBackend::kFused), ref = run(features::RecoverBackend::kLibtorch);
  EXPECT_LT((fused.first - ref.first).abs().max().item<double>(), 1e-11);
  EXPECT_LT((fused.second - ref.second).abs().max().item<double>(), 1e-9);
  // Unbatched and float, as the decoder gives it.
  const torch::Tensor ff = f0[0].to(torch::kFloat);
  EXPECT_LT((features::recover_joints(ff) - features::recover_joints(ff, features::RecoverBackend::kLibtorch)).abs().max().item<float>(), 1e-4f);
  EXPECT_EQ(features::recover_joints(ff).sizes(), (std::vector<int64_t>{150, 22, 3}));
}

TEST(Recover, GradientMatchesFiniteDifferences) {
  torch::manual_seed(7);
  torch::Tensor f = (torch::randn({2, 12, 263}, torch::kFloat64) * 0.2).requires_grad_(true);
  torch::Tensor w = torch::randn({2, 12, 22, 3}, torch::kFloat64);
  auto loss = [&](const torch::Tensor& x) { return (features::recover_joints(x) * w).sum(); };
  loss(f).backward();
  torch::Tensor g = f.grad();
  torch::NoGradGuard ng;
  // Channels read by R (0..66) and one that is not (200): gradient must be 0 there.
  for (int64_t ch : {0, 1, 2, 3, 4, 30, 66, 200})
    for (int64_t t : {0, 5, 11}) {
      torch::Tensor p = f.detach().clone(), m = f.detach().clone();
      double eps = 1e-6;
      p[1][t][ch] += eps;
      m[1][t][ch] -= eps;
      double fd = (loss(p).item<double>() - loss(m).item<double>()) / (2 * eps);
      EXPECT_NEAR(g[1][t][ch].item<double>(), fd, 1e-6 * std::max(1.0, std::abs(fd))) << "channel " << ch << " frame " << t;
    }
  EXPECT_EQ(g.index({torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(67, 263)}).abs().max().item<double>(), 0.0);
  // Last frame's velocities do not affect positions.
  EXPECT_EQ(g.index({torch::indexing::Slice(), 11, torch::indexing::Slice(0, 3)}).abs().max().item<double>(), 0.0);
}

// The copy must keep (frame, joint, axis) order even from a transposed, non-float32 view.
TEST(JointTensor, CopiesInFrameJointAxisOrder) {
  // base[a][t][k] = a*8 + t*4 + k; permuted to [t][k][a] and cut to k < 2: a strided [2, 2, 3] view.
  torch::Tensor base = torch::arange(3 * 2 * 4, torch::kFloat64).reshape({3, 2, 4});
  torch::Tensor j = base.permute({1, 2, 0}).narrow(1, 0, 2);
  ASSERT_FALSE(j.is_contiguous());
  auto p = features::joints_from_tensor(j, 30.f);
  ASSERT_EQ(p.frames, 2);
  ASSERT_EQ(p.joints, 2);
  EXPECT_EQ(p.fps, 30.f);
  for (int t = 0; t < 2; ++t)
    for (int k = 0; k < 2; ++k)
      for (int a = 0; a < 3; ++a) EXPECT_EQ(p.at(t, k)[a], float(a * 8 + t * 4 + k)) << t << " " << k << " " << a;
  EXPECT_THROW(features::joints_from_tensor(torch::zeros({4, 3})), Error);
  EXPECT_THROW(features::joints_from_tensor(torch::zeros({4, 22, 2})), Error);
  EXPECT_EQ(features::joints_from_tensor(torch::zeros({0, 22, 3})).frames, 0);
}
