#include <gtest/gtest.h>

#include "maskctl/control/body_prior.hpp"
#include "maskctl/control/joint_refinement.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "test_util.hpp"

using namespace maskctl;
using namespace maskctl::control;

namespace {

constexpr int kWrist = 20;

// Two copies of a straight synthetic walk [2, T, 22, 3].
torch::Tensor two_walks(int T) {
  torch::Tensor j = features::joints_to_tensor(test::synthetic_turn(T, 0.0));
  return torch::stack({j, j});
}

// How far the left wrist is out to the body's left [B, T] (synthetic_turn's straight walk keeps
// yaw 0.7, so the pelvis stays at one coordinate along it).
torch::Tensor wrist_out(const torch::Tensor& j) {
  const torch::Tensor left = torch::tensor({float(std::cos(0.7)), 0.0f, float(-std::sin(0.7))});
  return (j.select(2, kWrist) * left).sum(-1);
}

// The left wrist at most `bound` out on every frame (a hinge with a 5 mm solve margin, as the
// goal layer's one-sided bounds have).
JointObjective wrist_out_at_most(double bound) {
  return loss_objective(
      "wrist tucked in", [bound](const torch::Tensor& j) {
        torch::Tensor v = torch::relu(wrist_out(j) - bound + 0.005);
        return v.mean(1) + v.amax(1);
      },
      [bound](const torch::Tensor& j) { return (wrist_out(j) <= bound).all(1); });
}

}  // namespace

TEST(JointRefinement, MeetsAGoalTheJointsMustMoveForKeepingEveryBoneAndLeavesOtherRowsAlone) {
  const int T = 40;
  torch::Tensor start = two_walks(T);
  // 4 cm further in than the wrist ever is.
  const double bound = wrist_out(start[0].unsqueeze(0)).min().item<double>() - 0.04;
    JointRefinementJob job;
  job.iterations = 1000;
  ASSERT_EQ(job.Validate(), "");
  const torch::Tensor rows = torch::tensor(std::vector<uint8_t>{1, 0}).to(torch::kBool);
  JointRefinementJob::Result r = job.Run(start, rows, {wrist_out_at_most(bound)});
  EXPECT_GT(r.iterations, 0);
  EXPECT_LT(r.iterations, job.iterations);  // stopped once the goal held with its margin
  // The refined row meets the goal on every frame.
  EXPECT_LE(wrist_out(r.joints.narrow(0, 0, 1)).max().item<double>(), bound);
  // Every bone of every frame keeps its length to 7.5 mm: a soft term, which the skeleton fit
  // that follows in generation makes exact (the fit residual then judges the body).
  EXPECT_LT((bone_lengths(r.joints.narrow(0, 0, 1)) - bone_lengths(start.narrow(0, 0, 1))).abs().max().item<double>(), 7.5e-3);
  // The pelvis and the legs had no reason to move.
  for (int j : {0, 1, 2, 4, 5, 7, 8, 10, 11})
    EXPECT_LT((r.joints[0].select(1, j) - start[0].select(1, j)).norm(2, -1).max().item<double>(), 5e-3) << "joint " << j;
  // The other row is returned as it was, bit for bit.
  EXPECT_TRUE(torch::equal(r.joints[1], start[1]));
  // The wrist moves smoothly: its displacement's second difference over frames stays small.
  torch::Tensor d = r.joints[0].select(1, kWrist) - start[0].select(1, kWrist);
  torch::Tensor acc = d.narrow(0, 2, T - 2) - 2 * d.narrow(0, 1, T - 2) + d.narrow(0, 0, T - 2);
  EXPECT_LT(acc.norm(2, -1).max().item<double>(), 5e-3);
}

TEST(JointRefinement, ZeroIterationsOrNoRowsChangeNothingAndBadSettingsAreRefused) {
  torch::Tensor start = two_walks(12);
  JointRefinementJob job;
  const auto goal = wrist_out_at_most(-10.0);
  EXPECT_TRUE(torch::equal(job.Run(start, torch::zeros({2}, torch::kBool), {goal}).joints, start));
  job.iterations = 0;
  EXPECT_TRUE(torch::equal(job.Run(start, torch::ones({2}, torch::kBool), {goal}).joints, start));
  job.iterations = -1;
  EXPECT_NE(job.Validate(), "");
  job.iterations = 10;
  job.lr = 0;
  EXPECT_NE(job.Validate(), "");
  job.lr = 1e-3;
  job.bone_weight = -1;
  EXPECT_NE(job.Validate(), "");
}

// A target's distance stays positive until it is exact, so the refinement stops once a placing
// objective converges (ObjectiveValue::settled), not when its loss reaches 0: the obstacle
// course's arrival ran the refinement to its cap of 600 steps after it had converged in 50.
TEST(JointRefinement, StopsOnceAPlacedTargetHasConvergedThoughItsLossStaysPositive) {
  const int T = 40;
  torch::Tensor start = two_walks(T);
  // The left wrist at frame 20, 3 cm higher than it is: within 1 cm (tolerance 2 cm, converged at half).
  JointTargets targets{torch::zeros({2, T, 22, 3}), torch::zeros({2, T, 22}, torch::kBool)};
  targets.position[0][20][kWrist] = start[0][20][kWrist] + torch::tensor({0.f, 0.03f, 0.f});
  targets.mask[0][20][kWrist] = true;
  const JointObjective reach = joint_control_objective(targets, 0.02);
  JointRefinementJob job;
  job.iterations = 2000;
  const torch::Tensor rows = torch::tensor(std::vector<uint8_t>{1, 0}).to(torch::kBool);
  JointRefinementJob::Result r = job.Run(start, rows, {reach});
  const ObjectiveValue v = reach.evaluate(r.joints);
  EXPECT_TRUE(v.converged[0].item<bool>());
  EXPECT_GT(v.loss[0].item<double>(), 0.0);  // not exact, and it need not be
  EXPECT_GT(r.iterations, 0);
  EXPECT_LT(r.iterations, 200) << "ran on after the target converged";
  // By hand: within half the tolerance of the target, having started 3 cm from it.
  EXPECT_LE((r.joints[0][20][kWrist] - targets.position[0][20][kWrist]).norm().item<double>(), 0.01 + 1e-6);
}
