#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <functional>
#include <vector>

#include "maskctl/control/body_prior.hpp"
#include "maskctl/control/rigid_bones.hpp"
#include "maskctl/control/snap_to_targets.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/goals/physical.hpp"
#include "maskctl/skeleton/smpl22.hpp"

using namespace maskctl;
using namespace maskctl::control;

namespace {

// A T-pose-like body: joint k at its parent plus `bone` m along the rest direction (pelvis at 1 m).
torch::Tensor rest_body(int T, float bone = 0.1f) {
  torch::Tensor j = torch::zeros({1, T, 22, 3});
  for (int t = 0; t < T; ++t) {
    j[0][t][0][1] = 1.0;
    for (int k = 1; k < 22; ++k) {
      const int p = smpl22::kParents[size_t(k)];
      const auto& d = smpl22::kRestDirections[size_t(k)];
      for (int a = 0; a < 3; ++a) j[0][t][k][a] = j[0][t][p][a] + bone * d[size_t(a)];
    }
  }
  return j;
}

}  // namespace

TEST(BodyPrior, BoneLengthChangeByHandAndAgainstThePlainDataMetric) {
  torch::Tensor j = rest_body(5);
  // Stretch the right forearm (elbow 19 -> wrist 21) to 0.13 m at frame 2: 30% over its median 0.1.
  j[0][2][21][1] = j[0][2][19][1] - 0.13f;
  EXPECT_NEAR(bone_length_change(j).item<float>(), 0.3f, 1e-5);
  EXPECT_NEAR(eval::max_bone_length_change(features::joints_from_tensor(j[0])), 0.3, 1e-5);
}

TEST(BodyPrior, HoldsTheMotionToWhereItStarted) {
  // Started with the forearm 30% long at one frame: that much is allowed, more pays.
  torch::Tensor start = rest_body(5);
  start[0][2][21][1] = start[0][2][19][1] - 0.13f;
  JointObjective prior = bone_length_prior(0.02);
  ASSERT_TRUE(prior.regulariser);
  prior.begin(start);
  EXPECT_NEAR(prior.evaluate(start).loss.item<float>(), 0.f, 1e-6);
  torch::Tensor worse = start.clone();
  worse[0][2][21][1] = worse[0][2][19][1] - 0.15f;  // 50%: 0.2 over what it had
  ObjectiveValue v = prior.evaluate(worse);
  // Only that bone-frame pays: mean over 5 x 21 entries + max, 0.2 each.
  EXPECT_NEAR(v.loss.item<float>(), 0.2f / 105 + 0.2f, 1e-4);
  EXPECT_FALSE(v.met.item<bool>());
  // Descent moves the wrist (below the elbow) up, back toward the elbow: d loss / d y < 0.
  torch::Tensor w = worse.clone().requires_grad_(true);
  prior.evaluate(w).loss.sum().backward();
  EXPECT_LT(w.grad()[0][2][21][1].item<float>(), 0.f);
}

TEST(BodyPrior, AStartsWobbleAtOneFrameIsAllowedNearThatFrameOnly) {
  // The start's forearm is 30% long at frame 2 of 11; 10% at frame 4 (2 frames away) is allowed,
  // 10% at frame 8 pays 0.1 - 0.02 (the tolerance).
  torch::Tensor start = rest_body(11);
  start[0][2][21][1] = start[0][2][19][1] - 0.13f;
  JointObjective prior = bone_length_prior(0.02);
  prior.begin(start);
  torch::Tensor near = start.clone();
  near[0][4][21][1] = near[0][4][19][1] - 0.11f;
  EXPECT_NEAR(prior.evaluate(near).loss.item<float>(), 0.f, 1e-6);
  torch::Tensor far = start.clone();
  far[0][8][21][1] = far[0][8][19][1] - 0.11f;
  EXPECT_NEAR(prior.evaluate(far).loss.item<float>(), 0.08f / (11 * 21) + 0.08f, 1e-4);
}

TEST(BodyPrior, AccelerationAboveTheLimitOnTheRigidBodyByHand) {
  torch::Tensor j = rest_body(5);
  j.index({0, 2, torch::indexing::Slice(), 0}) += 0.1f;  // every joint jumps 0.1 m at frame 2: |a| = 0.2 at t = 1, 3
  JointObjective prior = acceleration_prior(0.133);
  EXPECT_TRUE(prior.judges_plausibility);
  ObjectiveValue v = prior.evaluate(j);
  EXPECT_NEAR(v.error.item<float>(), 0.2f, 1e-5);
  EXPECT_FALSE(v.met.item<bool>());
  // Entries: 3 frames x 22 joints; the jump frame has |a| = 0.2, frames 1 and 3 have 0.1.
  EXPECT_NEAR(v.loss.item<float>(), (0.2f - 0.133f) * 22 / 66 + (0.2f - 0.133f), 1e-5);
  // A forearm that grows 0.1 m along itself for one frame: the raw wrist accelerates by 0.2, but
  // re-boned to the median length (the fitted body) nothing moves.
  torch::Tensor stretch = rest_body(5);
  const auto wrist = smpl22::kRightWrist, elbow = smpl22::kRightElbow;
  torch::Tensor along = stretch[0][2][wrist] - stretch[0][2][elbow];
  stretch[0][2][wrist] += 0.1f * along / along.norm();
  ObjectiveValue s = prior.evaluate(stretch);
  EXPECT_NEAR(s.error.item<float>(), 0.f, 1e-5);
  EXPECT_TRUE(s.met.item<bool>());
  EXPECT_NEAR(s.loss.item<float>(), 0.f, 1e-7);
}

// The pelvis sinks 0.1 m into frame 2 and comes back 0.08 of it: steps 0.1, 0.08, 0.02, 0 against
// 0.0567. Loss = mean + max of the excess = (0.0433 + 0.0233) / 4 + 0.0433; d loss / d y2 = -1/4 - 1/4
// (both steps shrink as y2 rises) - 1 (the largest) = -1.5, by hand and by central differences.
TEST(BodyPrior, PelvisVerticalSpeedAboveTheLimitByHand) {
  torch::Tensor j = rest_body(5).to(torch::kDouble);
  j.index({0, 2, torch::indexing::Slice(), 1}) -= 0.1;
  j.index({0, 3, torch::indexing::Slice(), 1}) -= 0.02;
  j.index({0, torch::indexing::Slice(), smpl22::kPelvis, 0}) += torch::arange(5, torch::kDouble) * 0.3;  // x moves fast: not counted
  const double limit = 0.0567;
  JointObjective prior = pelvis_vertical_speed_prior(limit);
  EXPECT_TRUE(prior.judges_plausibility);
  EXPECT_TRUE(prior.regulariser);
  torch::Tensor x = j.clone().requires_grad_(true);
  ObjectiveValue v = prior.evaluate(x);
  EXPECT_NEAR(v.error.item<double>(), 0.1, 1e-9);
  EXPECT_FALSE(v.met.item<bool>());
  EXPECT_NEAR(v.loss.item<double>(), ((0.1 - limit) + (0.08 - limit)) / 4 + (0.1 - limit), 1e-9);
  v.loss.sum().backward();
  EXPECT_NEAR(x.grad()[0][2][smpl22::kPelvis][1].item<double>(), -1.5, 1e-9);
  auto loss_at = [&](double dy) {
    torch::Tensor k = j.clone();
    k[0][2][smpl22::kPelvis][1] += dy;
    return prior.evaluate(k).loss.item<double>();
  };
  EXPECT_NEAR((loss_at(1e-6) - loss_at(-1e-6)) / 2e-6, -1.5, 1e-5);
  EXPECT_DOUBLE_EQ(x.grad()[0][2][smpl22::kHead][1].item<double>(), 0.0);  // the pelvis alone
  // Under the limit: met, nothing to pay.
  ObjectiveValue calm = pelvis_vertical_speed_prior(0.2).evaluate(j);
  EXPECT_TRUE(calm.met.item<bool>());
  EXPECT_DOUBLE_EQ(calm.loss.item<double>(), 0.0);
}

TEST(MotionMetrics, AccelerationQuantileByHand) {
  // One joint moving with |a| = 0, 1, 2, ..., 9 cm/frame^2 over 12 frames.
  JointPositions m = JointPositions::zeros(12, 1);
  double x = 0, v = 0;
  for (int t = 0; t < 12; ++t) {
    m.at(t, 0)[0] = float(x);
    v += 0.01 * t;  // x[t+1] - 2 x[t] + x[t-1] = 0.01 * (t + 1)
    x += v;
  }
  EXPECT_NEAR(eval::acceleration_quantile({m}, 1.0), 0.10, 1e-5);
  EXPECT_NEAR(eval::acceleration_quantile({m}, 0.5), 0.05, 1e-5);  // nearest rank 5 of 10
}

TEST(BodyPrior, FeetSkateNoMoreThanInTheReferenceByHand) {
  // Reference: the body stands still, the left foot (joint 10) on the floor (y = 0).
  const int T = 6;
  torch::Tensor ref = rest_body(T);
  for (int t = 0; t < T; ++t) ref[0][t][smpl22::kLeftFoot][1] = 0.0f;
  JointObjective still = skating_prior(ref);
  EXPECT_NEAR(still.evaluate(ref).error.item<float>(), 0.0f, 1e-6);
  // The same foot slides 0.05 m per frame (1 m/s at 20 fps) along x from frame 2 on, on the floor:
  // too fast by 1 - 0.5 = 0.5 m/s, too low by (0.05 - 0) x 20 = 1: the violation is the smaller, 0.5.
  torch::Tensor slide = ref.clone();
  for (int t = 2; t < T; ++t) slide[0][t][smpl22::kLeftFoot][0] = slide[0][t][smpl22::kLeftFoot][0] + 0.05f * float(t - 1);
  ObjectiveValue v = still.evaluate(slide.requires_grad_());
  EXPECT_NEAR(v.error.item<float>(), 0.5f, 1e-4);
  EXPECT_FALSE(v.met.item<bool>());
  // Loss: (mean + max) of the excess over steps x 4 points, / fps: 4 steps of 0.5 among 5 x 4.
  EXPECT_NEAR(v.loss.item<float>(), (4 * 0.5f / 20 + 0.5f) / 20, 1e-5);
  // Its gradient slows the slide: descent pulls the last frame's foot back (-x).
  v.loss.sum().backward();
  EXPECT_GT(slide.grad()[0][T - 1][smpl22::kLeftFoot][0].item<float>(), 0);
  // A reference that slides the same way allows it.
  JointObjective sliding = skating_prior(slide.detach());
  EXPECT_NEAR(sliding.evaluate(slide.detach()).error.item<float>(), 0.0f, 1e-6);
  EXPECT_TRUE(sliding.evaluate(slide.detach()).met.item<bool>());
  // Without a reference nothing is allowed: the same slide pays as against the still reference.
  const ObjectiveValue none = skating_prior().evaluate(slide.detach());
  EXPECT_NEAR(none.error.item<float>(), 0.5f, 1e-4);
  EXPECT_NEAR(none.loss.item<float>(), (4 * 0.5f / 20 + 0.5f) / 20, 1e-5);
}

// Feet keep their heights within the band, up or down; other joints are free. By hand: one foot
// 1.5 cm up on one frame of 10 is 1 cm beyond a 5 mm band: error 0.01, loss = mean + max of the
// excess over the 10 x 4 foot entries = 0.01 / 40 + 0.01.
TEST(BodyPrior, FeetKeepTheirHeightsWithinTheBandByHand) {
  const torch::Tensor ref = rest_body(10);
  const JointObjective level = foot_height_prior(ref, 0.005);
  EXPECT_TRUE(level.regulariser);
  torch::Tensor j = ref.clone();
  j.select(2, 0).select(-1, 1).add_(0.3);                       // the pelvis rises: not a foot
  j[0][4][smpl22::kRightAnkle][1] = ref[0][4][smpl22::kRightAnkle][1] - 0.004;  // inside the band
  EXPECT_TRUE(level.evaluate(j).met.item<bool>());
  EXPECT_FLOAT_EQ(level.evaluate(j).loss.item<float>(), 0.f);
  j[0][6][smpl22::kLeftFoot][1] = ref[0][6][smpl22::kLeftFoot][1] + 0.015;
  const ObjectiveValue v = level.evaluate(j);
  EXPECT_FALSE(v.met.item<bool>());
  EXPECT_NEAR(v.error.item<float>(), 0.01f, 1e-6f);
  EXPECT_NEAR(v.loss.item<float>(), 0.01f / 40 + 0.01f, 1e-6f);
  j[0][6][smpl22::kLeftFoot][1] = ref[0][6][smpl22::kLeftFoot][1] - 0.015;  // as far down: the same
  EXPECT_NEAR(level.evaluate(j).error.item<float>(), 0.01f, 1e-6f);
}

TEST(BodyPrior, LimbsSinkNoDeeperThanInTheReferenceByHand) {
  // A body with 0.3 m bones whose arms hang 0.3 m in front of it (+z): no two checked capsules touch.
  const int T = 3;
  torch::Tensor ref = rest_body(T, 0.3f);
  for (int k : {smpl22::kLeftShoulder, smpl22::kRightShoulder, smpl22::kLeftElbow, smpl22::kRightElbow, smpl22::kLeftWrist,
                smpl22::kRightWrist})
    ref.select(2, k).select(2, 2).add_(0.3f);
  ASSERT_LE(goals::physical::self_penetration(ref).max().item<float>(), 0.0f);
  JointObjective prior = self_collision_prior(ref);  // slack 0.01 m
  EXPECT_NEAR(prior.evaluate(ref).error.item<float>(), 0.0f, 1e-6);
  EXPECT_TRUE(prior.evaluate(ref).met.item<bool>());
  // Frame 1: the right wrist 2 cm right (-x) of spine2, so the forearm runs from the elbow to 2 cm
  // from the torso's axis, nearest there. Its capsule
  // (radius 0.03) and the spine's (0.07) then overlap by 0.10 - 0.02 = 0.08 m, 0.07 beyond the slack.
  torch::Tensor j = ref.clone();
  j[0][1][smpl22::kRightWrist] = j[0][1][smpl22::kSpine2] + torch::tensor({-0.02f, 0.f, 0.f});
  torch::Tensor jg = j.clone().requires_grad_(true);
  ObjectiveValue v = prior.evaluate(jg);
  EXPECT_NEAR(v.error.item<float>(), 0.07f, 1e-5);
  EXPECT_FALSE(v.met.item<bool>());
  // Descent moves the wrist out of the torso: right is -x in SMPL's rest pose, so toward -x.
  v.loss.sum().backward();
  EXPECT_GT(jg.grad()[0][1][smpl22::kRightWrist][0].item<float>(), 0);
  EXPECT_EQ(jg.grad()[0][0].abs().sum().item<float>(), 0.0f);  // frames that do not collide get none
  // A reference that already holds the wrist there allows it (a hand resting on the belly).
  EXPECT_NEAR(self_collision_prior(j).evaluate(j).error.item<float>(), 0.0f, 1e-6);
}

TEST(RigidBones, EveryBoneGetsItsLengthAlongItsOwnDirection) {
  torch::Tensor j = rest_body(3);
  j[0][1][21][1] = j[0][1][19][1] - 0.13f;  // a stretched forearm at frame 1
  j[0][2][4][0] = j[0][2][4][0] + 0.05f;    // a bent left thigh at frame 2 (knee moved along x)
  torch::Tensor lengths = torch::full({1, 21}, 0.2f);
  torch::Tensor r = with_bone_lengths(j, lengths);
  torch::Tensor len = bone_lengths(r);
  EXPECT_NEAR((len - 0.2f).abs().max().item<float>(), 0.f, 1e-5);
  EXPECT_TRUE(torch::allclose(r.select(2, 0), j.select(2, 0)));  // the pelvis stays
  // Bone directions are the raw ones: the forearm still points down (-y) from the elbow.
  for (int t = 0; t < 3; ++t)
    for (int k = 1; k < 22; ++k) {
      const int p = smpl22::kParents[size_t(k)];
      torch::Tensor a = j[0][t][k] - j[0][t][p], b = r[0][t][k] - r[0][t][p];
      EXPECT_NEAR(torch::dot(a, b).item<float>() / (a.norm() * b.norm()).item<float>(), 1.f, 1e-5) << t << " " << k;
    }
  // The median lengths of the rest body are its 0.1 m; re-boned to them, a stretched bone is undone.
  torch::Tensor med = median_bone_lengths(j);
  EXPECT_NEAR((med - 0.1f).abs().max().item<float>(), 0.f, 1e-6);
  torch::Tensor back = with_bone_lengths(j, med);
  EXPECT_NEAR((back[0][1][21] - back[0][1][19]).norm().item<float>(), 0.1f, 1e-5);
  // A goal on the re-boned wrist gets no gradient from the forearm's length, only its direction:
  // d/d(wrist) of the re-boned wrist's height is orthogonal to the forearm.
  torch::Tensor x = j.clone().requires_grad_(true);
  with_bone_lengths(x, med)[0][1][21][1].backward();
  torch::Tensor g = x.grad()[0][1][21], forearm = j[0][1][21] - j[0][1][19];
  EXPECT_NEAR(torch::dot(g, forearm).item<float>(), 0.f, 1e-5);
}

// The fused kernel against the libtorch graph it replaces (values, and gradients in both arguments
// under a random upstream gradient), and its backward against central differences of its forward.
TEST(RigidBones, FusedMatchesTheLibtorchReferenceAndFiniteDifferences) {
  torch::manual_seed(3);
  const torch::Tensor j0 = (rest_body(5).repeat({3, 1, 1, 1}) + 0.03 * torch::randn({3, 5, 22, 3})).to(torch::kDouble);
  const torch::Tensor L0 = 0.05 + 0.2 * torch::rand({3, 21}, torch::kDouble);
  const torch::Tensor up = torch::randn({3, 5, 22, 3}, torch::kDouble);
  auto run = [&](RigidBonesBackend b) {
    torch::Tensor j = j0.clone().requires_grad_(true), L = L0.clone().requires_grad_(true);
    torch::Tensor r = with_bone_lengths(j, L, b);
    (r * up).sum().backward();
    return std::array<torch::Tensor, 3>{r.detach(), j.grad(), L.grad()};
  };
  const auto fused = run(RigidBonesBackend::kFused), ref = run(RigidBonesBackend::kLibtorch);
  for (int i = 0; i < 3; ++i) EXPECT_LT((fused[size_t(i)] - ref[size_t(i)]).abs().max().item<double>(), 1e-12) << i;
  // Finite differences of the fused forward, a few entries of each argument.
  auto value = [&](const torch::Tensor& j, const torch::Tensor& L) {
    return (with_bone_lengths(j, L, RigidBonesBackend::kFused) * up).sum().item<double>();
  };
  const double h = 1e-6;
  for (int64_t flat : {0, 7, 100, 333, 600, 871, 989}) {
    torch::Tensor a = j0.clone(), b = j0.clone();
    a.view(-1)[flat] += h, b.view(-1)[flat] -= h;
    EXPECT_NEAR(fused[1].view(-1)[flat].item<double>(), (value(a, L0) - value(b, L0)) / (2 * h), 1e-6) << flat;
  }
  for (int64_t flat : {0, 20, 41, 62}) {
    torch::Tensor a = L0.clone(), b = L0.clone();
    a.view(-1)[flat] += h, b.view(-1)[flat] -= h;
    EXPECT_NEAR(fused[2].view(-1)[flat].item<double>(), (value(j0, a) - value(j0, b)) / (2 * h), 1e-6) << flat;
  }
  // In float, as controlled generation runs it, within float precision of the reference.
  const torch::Tensor jf = j0.to(torch::kFloat), Lf = L0.to(torch::kFloat);
  EXPECT_LT((with_bone_lengths(jf, Lf) - with_bone_lengths(jf, Lf, RigidBonesBackend::kLibtorch)).abs().max().item<float>(), 1e-5f);
  EXPECT_THROW(with_bone_lengths(jf.select(0, 0), Lf), Error);
  EXPECT_THROW(with_bone_lengths(jf, Lf.narrow(1, 0, 20)), Error);
}

TEST(BodyPrior, AReferenceInWholeTokensShorterThanTheRequestIsExtendedByItsLastFrame) {
  // The unconstrained motion of a 7-frame request has 4 frames (one token); the priors hold the
  // 3 frames past it to the reference's last one.
  torch::Tensor ref = rest_body(4), j = rest_body(7);
  for (int t = 0; t < 4; ++t) ref[0][t][smpl22::kLeftFoot][1] = 0.0f;
  for (int t = 0; t < 7; ++t) j[0][t][smpl22::kLeftFoot][1] = 0.0f;
  j[0][6][smpl22::kLeftFoot][0] = j[0][6][smpl22::kLeftFoot][0] + 0.05f;  // slides at the last step, past the reference
  EXPECT_NEAR(skating_prior(ref).evaluate(j).error.item<float>(), 0.5f, 1e-4);
  EXPECT_NEAR(ground_prior(ref).evaluate(j).error.item<float>(), 0.0f, 1e-6);
  j[0][5][smpl22::kLeftFoot][1] = 0.2f;
  j[0][5][smpl22::kLeftAnkle][1] = 0.3f;
  j[0][5][smpl22::kRightAnkle][1] = 0.3f;
  j[0][5][smpl22::kRightFoot][1] = 0.3f;
  EXPECT_GT(ground_prior(ref).evaluate(j).error.item<float>(), 0.1f);  // the lowest foot 0.2 m up at frame 5
  // Bones: a 30% forearm at frame 6, past the reference, pays 0.3 - 0.02 as anywhere else.
  JointObjective bones = bone_length_prior(0.02, rest_body(4));
  torch::Tensor b = rest_body(7);
  EXPECT_NEAR(bones.evaluate(b).loss.item<float>(), 0.f, 1e-6);
  b[0][6][21][1] = b[0][6][19][1] - 0.13f;
  EXPECT_NEAR(bones.evaluate(b).loss.item<float>(), 0.28f / (7 * 21) + 0.28f, 1e-4);
}

TEST(BodyPrior, RigidityHoldsEachJointToTheReferencesDistanceFromARigidBodyByHand) {
  // A rigid body is its own re-boning: every residual is 0.
  torch::Tensor rigid = rest_body(5);
  EXPECT_NEAR(rigid_body_residual(rigid).abs().max().item<float>(), 0.f, 1e-5);
  // The spine (pelvis -> spine1) 5 cm long at frame 2, along its own direction (+y): re-boned to
  // its median 0.1 m, spine1 and every joint above it come back 5 cm; the pelvis, hips and legs stay.
  torch::Tensor j = rest_body(5);
  std::vector<int> above;
  for (int k = 1; k < 22; ++k) {
    int a = k;
    while (a > 0 && a != smpl22::kSpine1) a = smpl22::kParents[size_t(a)];
    if (a == smpl22::kSpine1) above.push_back(k);
  }
  for (int k : above) j[0][2][k][1] = j[0][2][k][1] + 0.05f;
  torch::Tensor r = rigid_body_residual(j);
  for (int k = 0; k < 22; ++k) {
    const bool moved = std::find(above.begin(), above.end(), k) != above.end();
    EXPECT_NEAR(r[0][2][k].item<float>(), moved ? 0.05f : 0.f, 1e-5) << k;
    EXPECT_NEAR(r[0][1][k].item<float>(), 0.f, 1e-5) << k;
  }
  // Held to the rigid body (nothing allowed), the prior pays that: mean + max of the excess.
  JointObjective held = rigidity_prior(rigid);
  ObjectiveValue v = held.evaluate(j);
  const float mean = 0.05f * float(above.size()) / (5 * 22);
  EXPECT_NEAR(v.loss.item<float>(), mean + 0.05f, 1e-5);
  EXPECT_NEAR(v.error.item<float>(), 0.05f, 1e-5);
  EXPECT_FALSE(v.met.item<bool>());
  // Held to a reference that bent its spine as far at another frame, it pays nothing: the
  // allowance is per joint, over the whole motion. A 2 cm slack takes 2 cm off every excess.
  torch::Tensor ref = rest_body(5);
  for (int k : above) ref[0][4][k][1] = ref[0][4][k][1] + 0.05f;
  EXPECT_NEAR(rigidity_prior(ref).evaluate(j).loss.item<float>(), 0.f, 1e-5);
  EXPECT_NEAR(rigidity_prior(rigid, 0.02).evaluate(j).error.item<float>(), 0.03f, 1e-5);
  // Per joint: a reference whose wrist alone is off does not license the spine.
  torch::Tensor wrist = rest_body(5);
  wrist[0][3][smpl22::kLeftWrist][1] = wrist[0][3][smpl22::kLeftWrist][1] - 0.08f;
  EXPECT_NEAR(rigidity_prior(wrist).evaluate(j).error.item<float>(), 0.05f, 1e-5);
}

// The snap by hand: one joint, 30 frames at the origin; targets at frames 10 (0.01 m along x) and
// 14 (0.01 m along z), and one at frame 25 farther than the radius. Spread 3: weights 1 - s/4.
// Controlled generation hands the accelerations and rigidity priors the rigid view it built for the
// goals (JointObjective::evaluate_rigid); on a wobbling, stretching body that must be what each
// prior computes on its own, loss, error, met and gradient.
TEST(BodyPrior, ThePriorsThatReboneTakeAGivenRigidViewAsTheirOwn) {
  torch::manual_seed(7);
  const torch::Tensor base = rest_body(12) + 0.03 * torch::randn({1, 12, 22, 3});
  const torch::Tensor reference = rest_body(12) + 0.01 * torch::randn({1, 12, 22, 3});
  for (const JointObjective& o : {acceleration_prior(0.02), rigidity_prior(reference, 0.0)}) {
    ASSERT_TRUE(o.evaluate_rigid) << o.name;
    torch::Tensor a = base.clone().requires_grad_(true), b = base.clone().requires_grad_(true);
    const ObjectiveValue own = o.evaluate(a);
    const ObjectiveValue given = o.evaluate_rigid(b, with_bone_lengths(b, median_bone_lengths(b)));
    EXPECT_GT(own.loss.item<double>(), 0.0) << o.name;  // the test needs a violation to compare
    EXPECT_NEAR(given.loss.item<double>(), own.loss.item<double>(), 1e-6) << o.name;
    EXPECT_NEAR(given.error.item<double>(), own.error.item<double>(), 1e-6) << o.name;
    EXPECT_EQ(given.met.item<bool>(), own.met.item<bool>()) << o.name;
    own.loss.sum().backward();
    given.loss.sum().backward();
    EXPECT_LT((a.grad() - b.grad()).abs().max().item<double>(), 1e-5) << o.name;
    // evaluate_all takes the given view where an objective has the entry point, the rest as before.
    const CombinedValue all = evaluate_all({o, ground_prior(reference, 0.01)}, base, with_bone_lengths(base, median_bone_lengths(base)));
    EXPECT_NEAR(all.loss.item<double>(), evaluate_all({o, ground_prior(reference, 0.01)}, base).loss.item<double>(), 1e-6) << o.name;
  }
}

// Each fused prior against the libtorch graph it replaces (loss, error, met, and the gradient
// under random per-sample weights), in double on a walking, wobbling body of two samples whose
// feet slide near the floor, so that every hinge has entries on both sides; its gradient against
// central differences of its own loss; and in float, as controlled generation runs it.
TEST(BodyPriorFused, EachPriorMatchesTheLibtorchReferenceAndFiniteDifferences) {
  torch::manual_seed(11);
  const int T = 14;
  torch::Tensor walk = rest_body(T).repeat({2, 1, 1, 1}).to(torch::kDouble);
  walk.select(-1, 1) -= 0.78;  // ankles and toes 2 cm above the floor, below the contact height
  walk.select(-1, 0) += 0.04 * torch::arange(T, torch::kDouble).view({1, T, 1});  // 0.8 m/s forward
  const torch::Tensor j0 = walk + 0.02 * torch::randn({2, T, 22, 3}, torch::kDouble);
  // The reference slides at 0.6 m/s: its allowance is smaller than the motion's violation.
  torch::Tensor reference = walk + 0.01 * torch::randn({2, T, 22, 3}, torch::kDouble);
  reference.select(-1, 0) -= 0.01 * torch::arange(T, torch::kDouble).view({1, T, 1});
  const torch::Tensor weights = torch::tensor({0.7, 1.3}, torch::kDouble);
  using B = BodyPriorBackend;
  const std::vector<std::function<JointObjective(B)>> priors = {
      [&](B b) { return bone_length_prior(0.02, reference, b); },
      [&](B b) { return bone_length_prior(0.02, {}, b); },
      [&](B b) { return acceleration_prior(0.03, b); },
      [&](B b) { return skating_prior(reference, b); },
      [&](B b) { return skating_prior({}, b); },
      [&](B b) { return rigidity_prior(reference, 0.0, b); },
  };
  for (const auto& make : priors) {
    const JointObjective fused = make(B::kFused), graph = make(B::kLibtorch);
    auto run = [&](const JointObjective& o, const torch::Tensor& at) {
      torch::Tensor j = at.clone().requires_grad_(true);
      const ObjectiveValue v = o.evaluate(j);
      (v.loss * weights).sum().backward();
      return std::make_pair(v, j.grad());
    };
    const auto [f, fg] = run(fused, j0);
    const auto [r, rg] = run(graph, j0);
    ASSERT_GT(r.loss.min().item<double>(), 0.0) << fused.name;  // every sample has an excess to compare
    // 1e-9: without a start the reference's tolerance is a float tensor (0.02 to 5e-10).
    EXPECT_LT((f.loss - r.loss).abs().max().item<double>(), 1e-9) << fused.name;
    EXPECT_LT((f.error - r.error).abs().max().item<double>(), 1e-9) << fused.name;
    EXPECT_TRUE(torch::equal(f.met, r.met)) << fused.name;
    EXPECT_LT((fg - rg).abs().max().item<double>(), 1e-10) << fused.name;
    auto value = [&](const torch::Tensor& j) { return (fused.evaluate(j).loss * weights).sum().item<double>(); };
    const double h = 1e-7;
    for (int64_t flat : {3, 100, 250, 777, 1040, 1500, 1801}) {
      torch::Tensor a = j0.clone(), b = j0.clone();
      a.view(-1)[flat] += h, b.view(-1)[flat] -= h;
      EXPECT_NEAR(fg.view(-1)[flat].item<double>(), (value(a) - value(b)) / (2 * h), 1e-5) << fused.name << " " << flat;
    }
    const torch::Tensor jf = j0.to(torch::kFloat);
    EXPECT_LT((fused.evaluate(jf).loss - graph.evaluate(jf).loss).abs().max().item<float>(), 1e-5f) << fused.name;
  }
}

TEST(SnapToTargets, KeyframesTakeTheTargetAndTheirNeighboursATriangleOfIt) {
  const int F = 30, W = 3;
  torch::Tensor j = torch::zeros({1, F, 22, 3});
  control::JointTargets t{torch::zeros({1, F, 22, 3}), torch::zeros({1, F, 22}, torch::kBool)};
  const int k = 20;  // left wrist
  t.position[0][10][k][0] = 0.01f, t.mask[0][10][k] = true;
  t.position[0][14][k][2] = 0.01f, t.mask[0][14][k] = true;
  t.position[0][25][k][1] = 0.05f, t.mask[0][25][k] = true;  // beyond 0.02 m: stays
  const torch::Tensor s = control::snap_to_targets(j, t, 0.02, W);
  auto at = [&](int f, int a) { return s[0][f][k][a].item<double>(); };
  EXPECT_NEAR(at(10, 0), 0.01, 1e-7);
  EXPECT_NEAR(at(14, 2), 0.01, 1e-7);
  EXPECT_NEAR(at(25, 1), 0.0, 1e-9);
  // Before frame 10 only its key reaches: 0.01 x (1 - s/4), nothing from 4 frames away on.
  EXPECT_NEAR(at(9, 0), 0.01 * 0.75, 1e-7);
  EXPECT_NEAR(at(7, 0), 0.01 * 0.25, 1e-7);
  EXPECT_NEAR(at(6, 0), 0.0, 1e-9);
  // Frame 12, halfway: both weigh 0.5, so max(w) x the mean = 0.5 x (0.005, 0, 0.005).
  EXPECT_NEAR(at(12, 0), 0.0025, 1e-7);
  EXPECT_NEAR(at(12, 2), 0.0025, 1e-7);
  // Frame 11: weights 0.75 (key 10) and 0.25 (key 14): 0.75 x (0.75 x 0.01, 0.25 x 0.01).
  EXPECT_NEAR(at(11, 0), 0.75 * 0.75 * 0.01, 1e-7);
  EXPECT_NEAR(at(11, 2), 0.75 * 0.25 * 0.01, 1e-7);
  EXPECT_NEAR(at(17, 2), 0.01 * 0.25, 1e-7);
  // Other joints never move.
  EXPECT_EQ((s.index({0, torch::indexing::Slice(), 3}).abs().sum()).item<double>(), 0.0);
  // Nothing within the radius: the input itself.
  EXPECT_TRUE(torch::equal(control::snap_to_targets(j, t, 0.001, W), j));
}
