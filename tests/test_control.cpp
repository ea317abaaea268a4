// MaskControl's inference side at tiny sizes: DES gradients against finite differences, the
// expectation against a hand computation, explicit masks, waypoint parsing, and the optimiser
// driving a single waypoint to its tolerance with the report saying so.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include "maskctl/eval/motion_metrics.hpp"

#include <cmath>
#include <filesystem>

#include "maskctl/control/controlled_generator.hpp"
#include "maskctl/control/des.hpp"
#include "maskctl/control/lbfgs.hpp"
#include "maskctl/control/objectives_for.hpp"
#include "maskctl/evaluation/joint_control.hpp"
#include "maskctl/control/joint_targets.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/control/body_prior.hpp"
#include "maskctl/goals/physical_limits.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/features/recover.hpp"
#include "tiny_model.hpp"

using namespace maskctl;
using namespace maskctl::control;

TEST(Des, ExpectationMatchesHandComputationAndPadIsZero) {
  // Two codes, no noise, tau 0.5: p = softmax([1, 0] / 0.5) = [e^2, 1] / (e^2 + 1).
  torch::Tensor logits = torch::tensor({1.0, 0.0}, torch::kFloat64).view({1, 1, 2}).repeat({1, 2, 1});
  torch::Tensor book = torch::tensor({{1.0, 2.0}, {3.0, -1.0}}, torch::kFloat64);
  torch::Tensor pad = torch::tensor({false, true}).view({1, 2});
  torch::Tensor e = expected_embedding(logits, book, 0.5, torch::Tensor(), pad);
  const double p0 = std::exp(2.0) / (std::exp(2.0) + 1.0), p1 = 1.0 - p0;
  EXPECT_NEAR(e[0][0][0].item<double>(), p0 * 1 + p1 * 3, 1e-12);
  EXPECT_NEAR(e[0][0][1].item<double>(), p0 * 2 - p1 * 1, 1e-12);
  EXPECT_EQ(e[0][1].abs().sum().item<double>(), 0.0);
}

TEST(Des, GumbelNoiseHasTheGumbelMeanAndIsSeeded) {
  at::Generator a = at::detail::createCPUGenerator(5), b = at::detail::createCPUGenerator(5);
  torch::Tensor ga = gumbel_like(torch::zeros({200000}), a), gb = gumbel_like(torch::zeros({200000}), b);
  EXPECT_TRUE(torch::equal(ga, gb));
  EXPECT_NEAR(ga.mean().item<double>(), 0.5772156649, 0.01);  // Euler-Mascheroni constant
  EXPECT_TRUE(torch::isfinite(ga).all().item<bool>());
}

// decode_joints decodes only the 67 channels R reads: the same joints and the same gradients as
// the whole 263-channel decode followed by R.
TEST(Des, DecodingOnlyWhatRReadsMatchesTheWholeDecode) {
  auto g = test::tiny_generator();
  torch::manual_seed(5);
  const int64_t D = g.tokenizer.model->config().code_dim;
  const torch::Tensor weights = torch::randn({2, 20, 22, 3});
  auto run = [&](bool whole, torch::Tensor& grad) {
    torch::Tensor e = torch::randn({2, 5, D}, torch::TensorOptions().dtype(torch::kFloat)).mul_(0.5);
    e = e.detach().clone().requires_grad_(true);
    const torch::Tensor j = whole ? features::recover_joints(g.tokenizer.norm.denormalise(g.tokenizer.model->decode_latent(e.transpose(1, 2))))
                                  : decode_joints(g.tokenizer, e);
    (j * weights).sum().backward();
    grad = e.grad().clone();
    return j.detach();
  };
  torch::Tensor g_whole, g_part;
  torch::manual_seed(6);
  const torch::Tensor whole = run(true, g_whole);
  torch::manual_seed(6);
  const torch::Tensor part = run(false, g_part);
  ASSERT_EQ(part.sizes(), whole.sizes());
  EXPECT_LT((part - whole).abs().max().item<double>(), 1e-5);
  EXPECT_LT((g_part - g_whole).abs().max().item<double>(), 1e-4 * std::max(1.0, g_whole.abs().max().item<double>()));
  EXPECT_GT(g_whole.abs().max().item<double>(), 0.0);
  EXPECT_THROW(g.tokenizer.model->decode_latent_channels(torch::zeros({1, D, 5}), 264), Error);
}

// The whole chain logits -> Gumbel-softmax -> codebook expectation -> decoder -> de-normalise -> R,
// in double precision, against central differences.
TEST(Des, GradientOfTheChainMatchesFiniteDifferences) {
  auto g = test::tiny_generator();
  g.tokenizer.model->to(torch::kFloat64);
  g.tokenizer.norm.mean = g.tokenizer.norm.mean.to(torch::kFloat64);
  g.tokenizer.norm.std = g.tokenizer.norm.std.to(torch::kFloat64);
  torch::manual_seed(4);
  const int64_t N = 3, K = 16;
  torch::Tensor C0 = g.tokenizer.model->quantizer->codebook(0).to(torch::kFloat64);
  torch::Tensor noise = torch::randn({1, N, K}, torch::kFloat64);
  torch::Tensor weights = torch::randn({1, 4 * N, 22, 3}, torch::kFloat64);
  auto f = [&](const torch::Tensor& l) { return (decode_joints(g.tokenizer, expected_embedding(l, C0, 0.7, noise, torch::Tensor())) * weights).sum(); };
  torch::Tensor l = torch::randn({1, N, K}, torch::kFloat64).requires_grad_(true);
  f(l).backward();
  torch::Tensor grad = l.grad().clone();
  torch::NoGradGuard ng;
  const double h = 1e-6;
  for (int probe = 0; probe < 12; ++probe) {
    int64_t n = probe % N, k = (probe * 5) % K;
    torch::Tensor lp = l.detach().clone(), lm = l.detach().clone();
    lp[0][n][k] += h;
    lm[0][n][k] -= h;
    double fd = (f(lp).item<double>() - f(lm).item<double>()) / (2 * h);
    double an = grad[0][n][k].item<double>();
    EXPECT_NEAR(an, fd, 1e-5 * std::max(1.0, std::abs(fd))) << "position " << n << " code " << k;
  }
}

TEST(JointControl, MasksAreExplicitAndTheOriginIsARealTarget) {
  torch::Tensor joints = torch::zeros({1, 4, 22, 3});
  joints[0][1][0] = torch::tensor({3.0f, 4.0f, 0.0f});  // pelvis at frame 1: 5 m from the origin
  joints[0][2][15] = torch::tensor({1.0f, 1.0f, 1.0f});
  JointTargets t{torch::zeros({1, 4, 22, 3}), torch::zeros({1, 4, 22}, torch::kBool)};
  t.mask[0][1][0] = true;                                  // target: the origin, a real target
  t.position[0][2][15] = torch::tensor({9.f, 9.f, 9.f});  // set but not masked: free
  ASSERT_EQ(t.Validate(), "");
  EXPECT_NEAR(joint_control_loss(joints, t)[0].item<double>(), 25.0, 1e-5);
  t.mask[0][3][20] = true;  // a second controlled entry, met exactly (wrist at the origin)
  EXPECT_NEAR(joint_control_loss(joints, t)[0].item<double>(), 12.5, 1e-5);
  auto err = joint_control_error(joints, t);
  EXPECT_NEAR(err.mean[0].item<double>(), 2.5, 1e-5);
  EXPECT_NEAR(err.max[0].item<double>(), 5.0, 1e-5);
  JointTargets none{torch::zeros({1, 4, 22, 3}), torch::zeros({1, 4, 22}, torch::kBool)};
  EXPECT_EQ(joint_control_loss(joints, none)[0].item<double>(), 0.0);
  JointTargets bad{torch::zeros({1, 4, 22, 3}), torch::zeros({1, 4, 21}, torch::kBool)};
  EXPECT_NE(bad.Validate(), "");
}

TEST(JointControl, ExcessCountsOnlyDistanceBeyondTheMarginAndMakesTheWorstPay) {
  // Three controlled pelvis frames 3, 1 and 0.2 cm from their targets; margin 0.5 cm: excesses
  // 2.5, 0.5 and 0 cm, mean 1 cm, max 2.5 cm -> 3.5 cm.
  torch::Tensor joints = torch::zeros({1, 3, 22, 3});
  joints[0][0][0][0] = 0.03f;
  joints[0][1][0][2] = 0.01f;
  joints[0][2][0][1] = 0.002f;
  JointTargets t{torch::zeros({1, 3, 22, 3}), torch::zeros({1, 3, 22}, torch::kBool)};
  for (int f = 0; f < 3; ++f) t.mask[0][f][0] = true;
  EXPECT_NEAR(joint_control_excess(joints, t, 0.005)[0].item<double>(), 0.035, 1e-6);
  EXPECT_NEAR(joint_control_excess(joints, t, 0.05)[0].item<double>(), 0.0, 1e-9);
  // The objective adds it at a quarter of its tolerance (1 cm -> 0.25 cm margin) to the mean
  // square: excesses 2.75, 0.75 and 0 cm, mean 1.1667 + max 2.75 cm.
  JointObjective o = joint_control_objective(t, 0.01);
  const double mean_square = (0.03 * 0.03 + 0.01 * 0.01 + 0.002 * 0.002) / 3;
  EXPECT_NEAR(o.evaluate(joints).loss[0].item<double>(), mean_square + 0.035 / 3 + 0.0275, 1e-6);
  EXPECT_FALSE(o.evaluate(joints).met[0].item<bool>());
  // Met at the tolerance, converged (the early stop) only at half of it.
  torch::Tensor near = torch::zeros({1, 3, 22, 3});
  near[0][0][0][0] = 0.008f;
  EXPECT_TRUE(o.evaluate(near).met[0].item<bool>());
  EXPECT_FALSE(o.evaluate(near).converged[0].item<bool>());
  near[0][0][0][0] = 0.004f;
  EXPECT_TRUE(o.evaluate(near).converged[0].item<bool>());
  // The worst entry's gradient carries the max's full weight: 1/3 (mean) + 1 (max) + 2 d / 3.
  torch::Tensor j = joints.clone().requires_grad_(true);
  o.evaluate(j).loss.sum().backward();
  EXPECT_NEAR(j.grad()[0][0][0][0].item<double>(), 1.0 / 3 + 1 + 2 * 0.03 / 3, 1e-4);
  EXPECT_NEAR(j.grad()[0][2][0][1].item<double>(), 2 * 0.002 / 3, 1e-5);  // within the margin: the mean square alone
}

TEST(JointControl, WaypointsParseByNameOrIndexAndBadOnesSayWhy) {
  Waypoint w = parse_waypoint("pelvis:40:1.5,0.9,-2");
  EXPECT_EQ(w.joint, 0);
  EXPECT_EQ(w.frame, 40);
  EXPECT_FLOAT_EQ(w.xyz[2], -2.f);
  EXPECT_EQ(parse_waypoint("15:0:0,0,0").joint, 15);
  auto message = [](const std::string& text) {
    try {
      parse_waypoint(text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("hed:1:0,0,0").find("unknown joint 'hed'"), std::string::npos);
  EXPECT_NE(message("22:1:0,0,0").find("0..21"), std::string::npos);
  EXPECT_NE(message("pelvis:x:0,0,0").find("FRAME"), std::string::npos);
  EXPECT_NE(message("pelvis:1:0,0").find("three coordinates"), std::string::npos);
  EXPECT_NE(message("pelvis:1:0,a,0").find("coordinate Y"), std::string::npos);
  EXPECT_NE(message("pelvis").find("JOINT:FRAME:X,Y,Z"), std::string::npos);
  auto t = targets_from_waypoints({w}, 60);
  EXPECT_EQ(t.mask.sum().item<int64_t>(), 1);
  EXPECT_TRUE(t.mask[0][40][0].item<bool>());
  EXPECT_THROW(targets_from_waypoints({w}, 40), Error);
}

// The tiny model, its controlled generator, and what it makes without objectives or a final stage.
struct TinyControl {
  model::Generator g = test::tiny_generator();
  ControlledGenerator cg{g};
  model::GenerateOptions opt;
  explicit TinyControl(uint64_t seed) { opt.seed = seed; }
  model::GeneratedMotion unconstrained(const std::vector<model::GenerateRequest>& reqs) {
    ControlSchedule none;
    none.final_iterations = 0;
    return cg.generate(reqs, opt, none, {})[0].motion;
  }
};

// Controlled generation left without a guidance scale guides at 4 (generate_options.hpp), the
// scale chosen under goals, not plain generation's 3: over seeds the unset motion is the 4's bit
// for bit, and for some seed the 3's differs (in the soft decode's floats, the tiny model's drawn
// codes being the same).
TEST(ControlledGenerator, AnUnsetGuidanceScaleIsTheUnderGoalsOne) {
  TinyControl tc(0);
  tc.opt.fit_skeleton = false;
  std::vector<model::GenerateRequest> reqs{{"a person walks forward", 32}, {"a person runs", 32}};
  ControlSchedule s;
  s.final_iterations = 0;
  auto joints = [&](std::optional<double> cfg, uint64_t seed) {
    tc.opt.cfg = cfg, tc.opt.seed = seed;
    auto m = tc.cg.generate(reqs, tc.opt, s, {});
    std::vector<float> xyz = m[0].motion.joints.xyz;
    xyz.insert(xyz.end(), m[1].motion.joints.xyz.begin(), m[1].motion.joints.xyz.end());
    return xyz;
  };
  bool three_differs = false;
  for (uint64_t seed = 0; seed < 12; ++seed) {
    const auto unset = joints(std::nullopt, seed);
    EXPECT_EQ(unset, joints(model::kCfgUnderGoals, seed)) << "seed " << seed;
    three_differs = three_differs || unset != joints(model::kCfgTextAlone, seed);
  }
  EXPECT_TRUE(three_differs);
}

TEST(ControlledGenerator, FinalStageDrivesOneWaypointWithinToleranceAndStopsEarly) {
  TinyControl tc(3);
  std::vector<model::GenerateRequest> reqs{{"a person walks forward", 30}};
  // Where the unconstrained motion puts the pelvis at frame 12, then a target 0.2 m away.
  auto free = tc.unconstrained(reqs);
  ASSERT_EQ(free.joints.frames, 30);
  const float* p = free.joints.at(12, 0);
  Waypoint w{0, 12, {p[0] + 0.12f, p[1] + 0.1f, p[2] - 0.12f}};
  auto targets = targets_from_waypoints({w}, 30);
  ControlSchedule s;
  s.final_iterations = 400;
  auto out = tc.cg.generate(reqs, tc.opt, s, {joint_control_objective(targets, 0.01)});
  const auto& r = out[0].report;
  ASSERT_EQ(r.objectives.size(), 1u);
  EXPECT_TRUE(r.all_met) << r.one_line();
  EXPECT_LE(r.objectives[0].error, 0.01);
  EXPECT_GT(r.final_iterations, 0);
  EXPECT_LT(r.final_iterations, 400) << "should stop once met";
  EXPECT_EQ(r.decoder_passes, r.logits_iterations + r.final_iterations);
  // Fitting is on (GenerateOptions::fit_skeleton): the output's fit at least, timed inside the final stage.
  EXPECT_GE(r.skeleton_fits, 1);
  EXPECT_GT(r.seconds_fit, 0);
  EXPECT_LE(r.seconds_fit, r.seconds_final);
  EXPECT_EQ(r.to_json().at("skeleton_fits").get<int>(), r.skeleton_fits);
  const float* q = out[0].motion.joints.at(12, 0);  // the written motion itself, not the report
  double d = std::sqrt(std::pow(q[0] - w.xyz[0], 2) + std::pow(q[1] - w.xyz[1], 2) + std::pow(q[2] - w.xyz[2], 2));
  EXPECT_LE(d, 0.01);
  EXPECT_NE(r.one_line().find("joint targets: pass"), std::string::npos) << r.one_line();
}

// Ceres' LBFGS against the analytic minimum of a quadratic, through libtorch gradients.
TEST(Lbfgs, FindsTheMinimumOfAQuadraticAndStopsWhereConverged) {
  torch::manual_seed(2);
  torch::Tensor m = torch::randn({6, 6}, torch::kDouble);
  const torch::Tensor a = m.matmul(m.t()) + 6 * torch::eye(6, torch::kDouble), b = torch::randn({6, 1}, torch::kDouble);
  const torch::Tensor best = torch::linalg_solve(a, b);  // the analytic minimum of x'Ax/2 - b'x
  auto f = [&](const torch::Tensor& x) {
    torch::Tensor v = x.view({6, 1});
    return LbfgsValue{(0.5 * v.t().matmul(a).matmul(v) - b.t().matmul(v)).sum(), false};
  };
  torch::Tensor x = torch::zeros({2, 3}, torch::kDouble);
  LbfgsResult r = minimise_lbfgs(x, f, {});
  EXPECT_LT((x.view({6, 1}) - best).abs().max().item<double>(), 1e-6) << r.termination;
  EXPECT_GT(r.evaluations, 1);
  EXPECT_FALSE(r.converged);
  // Stops at the first accepted point that says it converged, well before the minimum.
  torch::Tensor y = torch::zeros({2, 3}, torch::kDouble);
  const double start = f(y).loss.item<double>(), optimum = f(best.view({2, 3})).loss.item<double>();
  auto near = [&](const torch::Tensor& x) {
    LbfgsValue v = f(x);
    v.converged = v.loss.item<double>() < start + 0.5 * (optimum - start);
    return v;
  };
  LbfgsResult s = minimise_lbfgs(y, near, {});
  EXPECT_TRUE(s.converged);
  EXPECT_LT(s.evaluations, r.evaluations);
  EXPECT_LT(f(y).loss.item<double>(), start + 0.5 * (optimum - start));
  // The budget holds (checked after each accepted step) and the point is never worse than the start.
  torch::Tensor z = torch::zeros({2, 3}, torch::kDouble);
  LbfgsOptions two;
  two.max_evaluations = 2;
  LbfgsResult t = minimise_lbfgs(z, f, two);
  EXPECT_LE(f(z).loss.item<double>(), start);
  EXPECT_LE(t.iterations, 3);
  two.max_evaluations = 0;
  EXPECT_THROW(minimise_lbfgs(z, f, two), Error);
}

TEST(ControlledGenerator, LbfgsFinalStageMeetsAWaypointLikeAdamW) {
  TinyControl tc(3);
  std::vector<model::GenerateRequest> reqs{{"a person walks forward", 30}};
  auto free = tc.unconstrained(reqs);
  const float* p = free.joints.at(12, 0);
  Waypoint w{0, 12, {p[0] + 0.12f, p[1] + 0.1f, p[2] - 0.12f}};
  ControlSchedule s;
  s.final_iterations = 400;
  s.final_solver = FinalSolver::kLbfgs;
  auto out = tc.cg.generate(reqs, tc.opt, s, {joint_control_objective(targets_from_waypoints({w}, 30), 0.01)});
  const auto& r = out[0].report;
  EXPECT_TRUE(r.all_met) << r.one_line();
  EXPECT_GT(r.final_iterations, 0);
  EXPECT_LT(r.final_iterations, 400) << "should stop once met";
  const float* q = out[0].motion.joints.at(12, 0);
  EXPECT_LE(std::sqrt(std::pow(q[0] - w.xyz[0], 2) + std::pow(q[1] - w.xyz[1], 2) + std::pow(q[2] - w.xyz[2], 2)), 0.01);
}

TEST(ControlledGenerator, LogitsStageCountsItsPassesAndIsDeterministic) {
  TinyControl tc(8);
  auto& cg = tc.cg;
  auto& opt = tc.opt;
  opt.steps = 4;
  std::vector<model::GenerateRequest> reqs{{"a person runs", 24}, {"a person walks", 24}};
  JointTargets t{torch::zeros({2, 24, 22, 3}), torch::zeros({2, 24, 22}, torch::kBool)};
  t.mask.select(2, 0).fill_(true);  // the pelvis 5 m up on every frame: out of any reach (the fit's
  t.position.select(2, 0).select(2, 1).fill_(5.f);  // snap takes a target within 2 cm, so not the origin)
  ControlSchedule s;
  s.iterations_per_step = 3;
  s.final_iterations = 5;
  s.fit_rounds = 0;  // counted exactly; the rounds after the skeleton fit are tested below
  auto a = cg.generate(reqs, opt, s, {joint_control_objective(t, 1e-4)});
  auto b = cg.generate(reqs, opt, s, {joint_control_objective(t, 1e-4)});
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].report.logits_iterations, 12);
  EXPECT_EQ(a[0].report.final_iterations, 5);
  EXPECT_EQ(a[0].report.decoder_passes, 17);
  EXPECT_FALSE(a[0].report.all_met);
  EXPECT_NE(a[0].report.one_line().find("FAIL"), std::string::npos);
  for (size_t i = 0; i < 2; ++i) EXPECT_EQ(a[i].motion.joints.xyz, b[i].motion.joints.xyz);
  ControlSchedule bad;
  bad.tau = 0;
  EXPECT_THROW(cg.generate(reqs, opt, bad, {}), Error);
  EXPECT_THROW(cg.generate({{"a person runs", 24}, {"a person walks", 30}}, opt, s, {}), Error);
}

// A sample whose goals fail is generated again with logits steps and keeps the closer run; one
// that passes is left as it was. The reference: the two schedules run on their own.
TEST(ControlledGenerator, FailingSamplesAreRetriedWithLogitsStepsAndKeepTheCloserRun) {
  TinyControl tc(8);
  tc.opt.steps = 3;
  std::vector<model::GenerateRequest> reqs{{"a person runs", 24}};
  ObjectiveRequest q;
  q.body.enabled = false;
  q.waypoints = {Waypoint{0, 10, {0.f, 0.f, 0.f}}, Waypoint{0, 20, {0.f, 0.f, 0.f}}};  // the pelvis on the floor: out of reach
  q.waypoint_tolerance = 1e-4;
  ControlSchedule fast;
  fast.final_iterations = 6;
  fast.fit_rounds = 0;
  fast.refinement.iterations = 0;
  fast.retry_iterations_per_step = 0;
  EXPECT_EQ(ControlSchedule::fast().retry_iterations_per_step, 100);  // the default, chosen on val
  ControlSchedule logits = fast;
  logits.iterations_per_step = 2;
  logits.final_iterations = 9;  // the retry's own final stage (ControlSchedule::retry_final_iterations)
  ControlSchedule retrying = fast;
  retrying.retry_iterations_per_step = 2;
  retrying.retry_final_iterations = 9;
  const auto first = generate_under_request(tc.g, reqs, tc.opt, fast, q)[0];
  const auto second = generate_under_request(tc.g, reqs, tc.opt, logits, q)[0];
  const auto out = generate_under_request(tc.g, reqs, tc.opt, retrying, q)[0];
  ASSERT_FALSE(first.report.all_met);
  EXPECT_TRUE(out.report.retried);
  EXPECT_FALSE(first.report.retried);
  const bool second_closer = second.report.objectives[0].error < first.report.objectives[0].error;
  EXPECT_EQ(out.motion.joints.xyz, (second_closer ? second : first).motion.joints.xyz);
  EXPECT_DOUBLE_EQ(out.report.objectives[0].error, std::min(first.report.objectives[0].error, second.report.objectives[0].error));
  EXPECT_EQ(out.report.logits_iterations, 3 * 2);
  EXPECT_EQ(out.report.decoder_passes, first.report.decoder_passes + second.report.decoder_passes);
  EXPECT_EQ(out.report.skeleton_fits, first.report.skeleton_fits + second.report.skeleton_fits);
  EXPECT_NE(out.report.one_line().find("retried"), std::string::npos);
  // Within reach and within a generous tolerance: met by the first run, not retried.
  q.waypoint_tolerance = 10;
  const auto met = generate_under_request(tc.g, reqs, tc.opt, retrying, q)[0];
  EXPECT_TRUE(met.report.all_met);
  EXPECT_FALSE(met.report.retried);
  EXPECT_EQ(met.motion.joints.xyz, generate_under_request(tc.g, reqs, tc.opt, fast, q)[0].motion.joints.xyz);
  ControlSchedule bad;
  bad.retry_iterations_per_step = -1;
  EXPECT_NE(bad.Validate(), "");
}

// A sample that meets its goals with an implausible body (here: any fit residual above a limit of
// 0 m, which no fitted random model meets) is retried too; neither run is plausible, neither is
// closer, so it keeps the first. With a generous limit it is plausible and not retried.
TEST(ControlledGenerator, ImplausibleSamplesAreRetriedAndKeepTheFirstRunWhenNeitherIsBetter) {
  TinyControl tc(8);
  tc.opt.steps = 3;
  std::vector<model::GenerateRequest> reqs{{"a person runs", 24}};
  ObjectiveRequest q;
  q.body.skating = q.body.self_collision = q.body.rigidity = false;  // no reference motion needed
  q.waypoints = {Waypoint{0, 10, {0.f, 0.f, 0.f}}};
  q.waypoint_tolerance = 10;  // met by any motion
  q.body.fit_residual_limit = {0.0};
  ControlSchedule fast;
  fast.final_iterations = 4;
  fast.fit_rounds = 0;
  fast.refinement.iterations = 0;
  fast.skating_round_iterations = 0;
  fast.retry_iterations_per_step = 0;
  ControlSchedule retrying = fast;
  retrying.retry_iterations_per_step = 2;
  const auto first = generate_under_request(tc.g, reqs, tc.opt, fast, q)[0];
  ASSERT_TRUE(first.report.all_met);
  ASSERT_FALSE(first.report.plausible);
  EXPECT_NE(first.report.one_line().find("body implausible"), std::string::npos);
  EXPECT_EQ(first.report.to_json()["plausible"], false);
  const auto out = generate_under_request(tc.g, reqs, tc.opt, retrying, q)[0];
  EXPECT_TRUE(out.report.retried);
  EXPECT_FALSE(out.report.plausible);
  EXPECT_EQ(out.motion.joints.xyz, first.motion.joints.xyz);
  EXPECT_EQ(out.report.logits_iterations, 3 * 2);
  q.body.fit_residual_limit = {10.0};
  const auto fine = generate_under_request(tc.g, reqs, tc.opt, retrying, q)[0];
  EXPECT_TRUE(fine.report.plausible);
  EXPECT_FALSE(fine.report.retried);
}

// The docs/control.md example: a user's own hinge loss, no `met` (met when the loss is 0).
TEST(ControlledGenerator, UserHingeLossPlugsInAndIsMetAtZero) {
  TinyControl tc(5);
  // The optimiser itself, on the network's joints: a random model's bones change length so much
  // that no fixed skeleton holds an exact-zero hinge (the fitted case is the next test).
  tc.opt.fit_skeleton = false;
  std::vector<model::GenerateRequest> reqs{{"a person walks", 20}};
  auto free = tc.unconstrained(reqs);
  float top = -1e9f;
  for (int t = 0; t < 20; ++t) top = std::max(top, free.joints.at(t, 15)[1]);
  const double limit = top - 0.03;  // the free motion's head goes above this
  JointObjective head_low = loss_objective("head low", [limit](const torch::Tensor& j) { return torch::relu(j.select(2, 15).select(-1, 1) - limit).mean(1); });
  ControlSchedule s;
  s.final_iterations = 300;
  auto out = tc.cg.generate(reqs, tc.opt, s, {head_low});
  EXPECT_TRUE(out[0].report.all_met) << out[0].report.one_line();
  EXPECT_EQ(out[0].report.objectives[0].loss, 0.0);
  for (int t = 0; t < 20; ++t) EXPECT_LE(out[0].motion.joints.at(t, 15)[1], limit + 1e-6) << "frame " << t;
}

TEST(ControlledGenerator, GoalsAreJudgedOnTheFittedMotionAndTheRoundsCount) {
  TinyControl tc(4);
  std::vector<model::GenerateRequest> reqs{{"a person walks forward", 30}};
  auto free = tc.unconstrained(reqs);
  const float* p = free.joints.at(20, 20);  // the left wrist: not the fit's free root
  Waypoint w{20, 20, {p[0] + 0.1f, p[1] + 0.05f, p[2]}};
  ControlSchedule s;
  s.final_iterations = 300;
  auto out = tc.cg.generate(reqs, tc.opt, s, {joint_control_objective(targets_from_waypoints({w}, 30), 0.01)});
  const auto& m = out[0].motion;
  ASSERT_TRUE(m.fit.has_value());
  // The report's error is the written (fitted) motion's distance, computed here by hand.
  const float* q = m.joints.at(20, 20);
  const double d = std::sqrt(std::pow(q[0] - w.xyz[0], 2) + std::pow(q[1] - w.xyz[1], 2) + std::pow(q[2] - w.xyz[2], 2));
  EXPECT_NEAR(out[0].report.objectives[0].error, d, 1e-5);
  EXPECT_EQ(out[0].report.all_met, d <= 0.01);
  // Written bones are constant; the network's were not.
  EXPECT_LT(eval::max_bone_length_change(m.joints), 1e-4);
  EXPECT_GT(eval::max_bone_length_change(m.raw_joints), 1e-2);
  EXPECT_EQ(out[0].report.decoder_passes, out[0].report.logits_iterations + out[0].report.final_iterations);
}

namespace {

// A pelvis waypoint at frame 15 of `free`, `dx` m along x from where that motion puts the pelvis.
Waypoint beside(const model::GeneratedMotion& free, float dx) {
  const float* p = free.joints.at(15, 0);
  return Waypoint{0, 15, {p[0] + dx, p[1], p[2]}};
}

}  // namespace

TEST(ControlledGenerator, BodyRoundsRepairABentBodyAndNeverKeepAWorseOne) {
  TinyControl tc(6);
  std::vector<model::GenerateRequest> reqs{{"a person walks forward", 30}};
  auto free = tc.unconstrained(reqs);
  const Waypoint w = beside(free, 0.05f);
  auto run = [&](int rounds, double limit) {
    ControlSchedule s;
    s.final_iterations = 300;
    s.fit_rounds = rounds;
    s.skating_round_iterations = 0;  // SkatingRoundRunsWhereGoalsHoldAndKeepsOnlyLessSkating
    auto bones = bone_length_prior(0.02, features::joints_to_tensor(free.joints).unsqueeze(0));
    bones.fit_residual_limit = torch::full({1}, limit, torch::kDouble);
    return tc.cg.generate(reqs, tc.opt, s, {joint_control_objective(targets_from_waypoints({w}, 30), 0.1), bones})[0];
  };
  auto once = run(0, 0.0);
  ASSERT_TRUE(once.motion.fit.has_value());
  // A limit no body meets: every round runs, and each sample keeps its best one, goals first.
  auto repaired = run(3, 0.0);
  EXPECT_EQ(repaired.report.final_iterations, once.report.final_iterations + 3 * ControlSchedule{}.fit_round_iterations);
  EXPECT_GE(repaired.report.all_met, once.report.all_met) << repaired.report.one_line();
  if (repaired.report.all_met == once.report.all_met) EXPECT_LE(repaired.motion.fit->max_residual_m, once.motion.fit->max_residual_m + 1e-12);
  // A limit the body already meets: no round.
  auto plausible = run(3, 10.0);
  EXPECT_EQ(plausible.report.final_iterations, once.report.final_iterations);
}

// The joint refinement tried right after the final stage stops at its own cap
// (ControlSchedule::first_refinement_iterations); the one after the fit rounds runs to the full
// count. A waypoint 10 m off is out of any refinement's reach, so neither settles early.
TEST(ControlledGenerator, TheFirstRefinementStopsAtItsOwnCap) {
  TinyControl tc(6);
  std::vector<model::GenerateRequest> reqs{{"a person walks forward", 30}};
  const Waypoint far = beside(tc.unconstrained(reqs), 10.f);
  auto run = [&](int first) {
    ControlSchedule s;
    s.final_iterations = 20;
    s.fit_rounds = 0;
    s.skating_round_iterations = 0;
    s.refinement.iterations = 60;
    s.refinement.rounds = 1;
    s.first_refinement_iterations = first;
    return tc.cg.generate(reqs, tc.opt, s, {joint_control_objective(targets_from_waypoints({far}, 30), 0.01)})[0];
  };
  const auto capped = run(25), none = run(0), whole = run(1000);
  EXPECT_FALSE(capped.report.all_met);
  EXPECT_EQ(none.report.refinement_iterations, 60);
  EXPECT_EQ(capped.report.refinement_iterations, 25 + 60);
  EXPECT_EQ(whole.report.refinement_iterations, 60 + 60);  // never more than the refinement's own count
  ControlSchedule bad;
  bad.first_refinement_iterations = -1;
  EXPECT_NE(bad.Validate(), "");
  bad = ControlSchedule{};
  bad.fit_round_failing_lr_ratio = 0;
  EXPECT_NE(bad.Validate(), "");
}

// The skating round (ControlSchedule::skating_round_iterations) runs only where every goal holds
// with a plausible body, and what it keeps meets the goals with feet that skate no more (the
// no-allowance skating prior's loss, computed here on the written joints).
TEST(ControlledGenerator, SkatingRoundRunsWhereGoalsHoldAndKeepsOnlyLessSkating) {
  TinyControl tc(6);
  std::vector<model::GenerateRequest> reqs{{"a person walks forward", 30}};
  // A goal that puts the ankles and feet (7, 8, 10, 11) near the floor (their mean height) ...
  const torch::Tensor feet_joints = torch::tensor({7, 8, 10, 11});
  auto feet_low = [&](double below) {
    return loss_objective(
        "feet low", [=](const torch::Tensor& j) { return torch::relu(j.index_select(2, feet_joints).select(-1, 1) - 0.02).mean({1, 2}); },
        [=](const torch::Tensor& j) { return j.index_select(2, feet_joints).select(-1, 1).mean({1, 2}) <= below; });
  };
  // ... while the pelvis travels 1.5 m in x over the 30 frames (1 m/s: the feet slide with it).
  auto free = tc.unconstrained(reqs);
  const float* p0 = free.joints.at(0, 0);
  const std::vector<Waypoint> travel{{0, 0, {p0[0], p0[1], p0[2]}}, {0, 29, {p0[0] + 1.5f, p0[1], p0[2]}}};
  auto run = [&](int skating, double below) {
    ControlSchedule s;
    s.final_iterations = 300;
    s.skating_round_iterations = skating;
    s.skating_round_checks = 2;
    s.refinement.iterations = 0;  // the round starts from the decoder's embeddings, not moved joints
    // The round's prior sees the raw joints, as the body priors do: with the goals on them too,
    // the feet the goal holds low are the ones it sees (the random model's bones stretch a lot).
    s.rigid_goals = false;
    return tc.cg.generate(reqs, tc.opt, s, {joint_control_objective(targets_from_waypoints(travel, 30), 0.1), feet_low(below)})[0];
  };
  const JointObjective feet = skating_prior();
  auto skating = [&](const ControlledMotion& m) {
    return feet.evaluate(features::joints_to_tensor(m.motion.joints).unsqueeze(0)).loss.item<double>();
  };
  auto plain = run(0, 0.04), polished = run(20, 0.04);
  ASSERT_TRUE(plain.report.all_met) << plain.report.one_line();
  ASSERT_GT(skating(plain), 0);  // the feet slide: the round has work
  EXPECT_EQ(polished.report.final_iterations, plain.report.final_iterations + 20);
  EXPECT_TRUE(polished.report.all_met) << polished.report.one_line();
  EXPECT_LE(skating(polished), skating(plain) + 1e-12);
  // A goal out of reach (feet 1 m below the floor): no skating round.
  auto failing = run(0, -1.0), unpolished = run(20, -1.0);
  ASSERT_FALSE(failing.report.all_met);
  EXPECT_EQ(unpolished.report.final_iterations, failing.report.final_iterations);
}

// A refined motion (its joints moved, not decoded) cannot take the skating round: its feet are
// refined against sliding instead, each held within 5 mm of its height (lifted out of contact they
// would no longer count as planted), and it keeps that only where every goal still holds and the
// feet skate less. Here the decoder gets one pass, so the goals are met by the refinement alone.
TEST(ControlledGenerator, RefinedMotionsFeetStopSlidingAtTheirHeights) {
  TinyControl tc(6);
  std::vector<model::GenerateRequest> reqs{{"a person walks forward", 30}};
  const torch::Tensor feet_joints = torch::tensor({7, 8, 10, 11});
  JointObjective feet_low = loss_objective(
      "feet low", [=](const torch::Tensor& j) { return torch::relu(j.index_select(2, feet_joints).select(-1, 1) - 0.02).mean({1, 2}); },
      [=](const torch::Tensor& j) { return j.index_select(2, feet_joints).select(-1, 1).mean({1, 2}) <= 0.04; });
  auto free = tc.unconstrained(reqs);
  const float* p0 = free.joints.at(0, 0);
  const std::vector<Waypoint> travel{{0, 0, {p0[0], p0[1], p0[2]}}, {0, 29, {p0[0] + 0.5f, p0[1], p0[2]}}};
  auto run = [&](int skating) {
    ControlSchedule s;
    s.final_iterations = 1;
    s.fit_rounds = 0;
    s.retry_iterations_per_step = 0;
    s.skating_round_iterations = skating;
    s.rigid_goals = false;
    return tc.cg.generate(reqs, tc.opt, s, {joint_control_objective(targets_from_waypoints(travel, 30), 0.1), feet_low})[0];
  };
  const JointObjective skate = skating_prior();
  auto joints = [](const ControlledMotion& m) { return features::joints_to_tensor(m.motion.joints).unsqueeze(0); };
  auto plain = run(0), polished = run(100);
  ASSERT_TRUE(plain.report.all_met) << plain.report.one_line();
  ASSERT_GT(plain.report.refinement_iterations, 0);
  const double before = skate.evaluate(joints(plain)).loss.item<double>();
  ASSERT_GT(before, 0);  // the feet slide: the step has work
  EXPECT_GT(polished.report.refinement_iterations, plain.report.refinement_iterations) << "the feet step ran";
  EXPECT_TRUE(polished.report.all_met) << polished.report.one_line();
  EXPECT_LT(skate.evaluate(joints(polished)).loss.item<double>(), before);
  // Not by lifting them: the feet stay at their heights (the 5 mm band, and the refit's few
  // millimetres), so as many foot-frames stay in contact.
  const torch::Tensor y0 = joints(plain).index_select(2, feet_joints).select(-1, 1), y1 = joints(polished).index_select(2, feet_joints).select(-1, 1);
  EXPECT_LT((y1 - y0).abs().mean().item<double>(), 0.005);
  EXPECT_GE((y1 < goals::physical::kContactHeight).sum().item<int64_t>(), (y0 < goals::physical::kContactHeight).sum().item<int64_t>() - 2);
}

// Joint refinement (JointRefinementJob) runs again from the best motion only where a round was
// kept: a rejected round would start from the same joints and, being deterministic, end the same.
// A goal that fails whatever the joints do (no gradient, never met) leaves the refined joints
// where they were; refitting a fitted motion lowers its residual for a few rounds (kept), then no
// more, and the rounds stop by themselves well below a cap of 100 (which they all ran before:
// 2 x 100 x 10 steps).
TEST(ControlledGenerator, JointRefinementStopsAfterARoundNothingKept) {
  TinyControl tc(3);
  std::vector<model::GenerateRequest> reqs{{"a person walks", 20}};
  JointObjective never = loss_objective(
      "never", [](const torch::Tensor& j) { return j.select(2, 15).select(-1, 1).mean(1) * 0 + 1; },
      [](const torch::Tensor& j) { return torch::zeros({j.size(0)}, torch::kBool); });
  auto run = [&](int rounds) {
    ControlSchedule s;
    s.final_iterations = 3;
    s.fit_rounds = 0;
    s.skating_round_iterations = 0;
    s.refinement.iterations = 10;
    s.refinement.rounds = rounds;
    return tc.cg.generate(reqs, tc.opt, s, {never})[0];
  };
  const auto uncapped = run(100);
  ASSERT_FALSE(uncapped.report.all_met);
  EXPECT_GE(uncapped.report.refinement_iterations, 2 * 10);  // both calls ran at least one round
  EXPECT_LE(uncapped.report.refinement_iterations, 2 * 10 * 10) << uncapped.report.one_line();
}

// Goals see a rigid body (control/rigid_bones.hpp) while the body priors see the raw joints: an
// objective that records what it is shown sees every bone at one length over frames with
// rigid_goals, and the random model's wobbling bones without.
TEST(ControlledGenerator, GoalsSeeARigidBodyAndBodyPriorsTheRawJoints) {
  TinyControl tc(3);
  std::vector<model::GenerateRequest> reqs{{"a person walks", 20}};
  auto spread_seen = [&](bool rigid, bool body) {
    auto worst = std::make_shared<double>(0.0);
    JointObjective o = loss_objective("spy", [worst](const torch::Tensor& j) {
      torch::Tensor len = bone_lengths(j.detach());
      *worst = std::max(*worst, (len.amax(1) - len.amin(1)).max().item<double>());
      return j.select(2, 21).select(-1, 1).mean(1) * 0;  // never met below zero: a constant 0 loss
    });
    o.body = body;
    o.regulariser = body;
    ControlSchedule s;
    s.final_iterations = 3;
    s.early_stop = false;
    s.fit_rounds = 0;
    s.refinement.iterations = 0;
    s.rigid_goals = rigid;
    // A second, real goal so the stage runs (a lone body prior is not a goal to optimise for).
    JointObjective head = loss_objective("head", [](const torch::Tensor& j) { return j.select(2, 15).select(-1, 1).mean(1) * 0; });
    tc.cg.generate(reqs, tc.opt, s, {o, head});
    return *worst;
  };
  EXPECT_LT(spread_seen(true, false), 1e-5);   // a goal, rigid: one length per bone
  EXPECT_GT(spread_seen(false, false), 1e-3);  // a goal, raw: the network's wobble
  EXPECT_GT(spread_seen(true, true), 1e-3);    // a body prior sees the raw joints either way
}

TEST(EvalControl, DensitiesAndJointsAreCheckedBeforeAnyWork) {
  evaluation::JointControlOptions job;
  EXPECT_EQ(job.Validate(), "");  // the protocol's five densities, pelvis
  for (const char* bad : {"0", "-2", "abc", "5x", "0%", "101%", "%"}) {
    job.densities = {"1", bad};
    EXPECT_NE(job.Validate().find(std::string("'") + bad + "'"), std::string::npos) << bad << ": " << job.Validate();
  }
  job.densities = {"3", "12.5%"};
  EXPECT_EQ(job.Validate(), "");
  job.joints = "neck";  // a real joint, but not one of the protocol's six
  EXPECT_NE(job.Validate().find("'neck'"), std::string::npos);
  job.joints = "cross";
  EXPECT_EQ(job.Validate(), "");
}

TEST(ControlSchedule, LearningRateFollowsACosineToItsEndRatio) {
  ControlSchedule s;  // fast: ends at 0.05 x
  EXPECT_DOUBLE_EQ(s.lr_at(0.2, 0, 150), 0.2);
  EXPECT_NEAR(s.lr_at(0.2, 149, 150), 0.01, 1e-12);
  EXPECT_NEAR(s.lr_at(0.2, 50, 101), 0.2 * (0.05 + 0.95 * 0.5), 1e-12);   // half way: cos(pi/2) = 0
  EXPECT_NEAR(s.lr_at(0.2, 25, 101), 0.2 * (0.05 + 0.95 * (0.5 + 0.5 * std::sqrt(0.5))), 1e-12);  // a quarter: cos(pi/4)
  EXPECT_DOUBLE_EQ(s.lr_at(0.2, 0, 1), 0.2);
  ControlSchedule r = ControlSchedule::reference();  // constant
  EXPECT_DOUBLE_EQ(r.lr_at(6e-2, 77, 100), 6e-2);
  for (double bad : {0.0, -0.5, 1.5}) {
    s.lr_end_ratio = bad;
    EXPECT_NE(s.Validate(), "") << bad;
  }
}

// The shipped model's walk has planted feet. Under a loose pelvis target the output keeps a
// locked fit (ControlSchedule::lock_feet_where_goals_hold): its feet skate less than the unlocked
// fit's, and every goal the unlocked output met still holds.
TEST(ControlledGenerator, TheShippedWalkKeepsALockedFitWhereTheGoalStillHolds) {
  const auto dir = std::filesystem::path(MASKCTL_SOURCE_DIR) / "models" / "default";
  if (!std::filesystem::exists(dir / "t2m.ckpt")) GTEST_SKIP() << "no shipped weights";
  model::Generator g = model::Generator::load(dir);
  ControlledGenerator cg{g};
  model::GenerateOptions opt;
  opt.seed = 1;
  opt.fit.foot_lock.enabled = false;  // as `generate --goals` fits (--foot-lock auto)
  std::vector<model::GenerateRequest> reqs{{"a person walks forward", 80}};
  ControlSchedule none;
  none.final_iterations = 0;
  const auto free = cg.generate(reqs, opt, none, {})[0].motion;
  const float* p = free.joints.at(79, 0);
  Waypoint w{0, 79, {p[0] + 0.2f, p[1], p[2] - 0.2f}};
  auto run = [&](bool lock) {
    ControlSchedule s;
    s.lock_feet_where_goals_hold = lock;
    // The lock's own effect: the skating round before it leaves this walk's feet sliding on one
    // frame in 79 either way.
    s.skating_round_iterations = 0;
    return cg.generate(reqs, opt, s, {joint_control_objective(targets_from_waypoints({w}, 80), 0.05)})[0];
  };
  const auto plain = run(false), locked = run(true);
  ASSERT_TRUE(plain.motion.fit && locked.motion.fit);
  EXPECT_EQ(plain.motion.fit->foot_locked_frames, 0);
  EXPECT_GT(locked.motion.fit->foot_locked_frames, 0);
  EXPECT_GE(locked.report.all_met, plain.report.all_met) << locked.report.one_line();
  EXPECT_LT(eval::foot_skating_ratio(locked.motion.joints), eval::foot_skating_ratio(plain.motion.joints));
  EXPECT_LT(eval::max_bone_length_change(locked.motion.joints), 1e-4);  // still the fitted skeleton
}
