// MaskControl's Logits Regularizer (METHOD.md 4): the zero-initialised branch leaves the base's
// logits bit-identical, DES gradients through the branch match central finite differences, the
// control mask is drawn as the method says, and training on real clips lowers the motion loss.
#include <gtest/gtest.h>

#include "maskctl/control/controlled_generator.hpp"
#include "maskctl/control/des.hpp"
#include "maskctl/control/train_regularizer.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/evaluation/regularizer_steering.hpp"
#include "maskctl/model/logits_regularizer.hpp"
#include "maskctl/model/maskgit.hpp"
#include "maskctl/model/train_tokenizer.hpp"
#include "maskctl/model/train_transformer.hpp"
#include "test_util.hpp"
#include "tiny_model.hpp"

using namespace maskctl;
using namespace maskctl::model;

namespace {

struct Inputs {
  torch::Tensor emb, text, pad, signal;
};

Inputs inputs(Generator& g, int64_t N) {
  torch::manual_seed(5);
  torch::Tensor ids = torch::randint(g.masked.model->config().codes, {2, N}, torch::kLong);
  torch::Tensor words = torch::tensor(std::vector<int64_t>{2, 3, 4, 5, 2, 3, 6, 0}).view({2, 4});
  torch::Tensor pad = torch::zeros({2, N}, torch::kBool);
  pad[1][N - 1] = true;
  return {g.masked.model->embed(ids), g.masked.model->text_feature(words, torch::Tensor()), pad, torch::randn({2, 4 * N, 36}) * 3};
}

}  // namespace

TEST(LogitsRegularizer, ZeroInitialisedBranchLeavesTheBaseLogitsBitIdentical) {
  Generator g = test::tiny_generator();
  LogitsRegularizer r = test::tiny_regularizer(g);
  Inputs in = inputs(g, 6);
  torch::NoGradGuard ng;
  torch::Tensor base = g.masked.model->forward_embedded(in.emb, in.text, in.pad);
  EXPECT_TRUE(torch::equal(r->forward_embedded(*g.masked.model, in.emb, in.text, in.pad, in.signal), base));
  // The copy starts as the base's layers, and a non-zero branch does change the logits.
  auto src = g.masked.model->layers[0]->named_parameters();
  for (auto& p : r->copy[0]->named_parameters()) EXPECT_TRUE(torch::equal(p.value(), src[p.key()])) << p.key();
  r->zero_out[0]->as<torch::nn::Linear>()->weight.normal_(0, 0.1);
  EXPECT_FALSE(torch::allclose(r->forward_embedded(*g.masked.model, in.emb, in.text, in.pad, in.signal), base));
}

TEST(LogitsRegularizer, OutsideGuidanceAddsTheConditionalPassesSteeringToTheBasesGuidedLogits) {
  Generator g = test::tiny_generator();
  LogitsRegularizer r = test::tiny_regularizer(g);
  Inputs in = inputs(g, 6);
  torch::NoGradGuard ng;
  torch::Tensor words_u = torch::zeros({2, 4}, torch::kLong);
  const torch::Tensor text_u = g.masked.model->text_feature(words_u, torch::ones({2}, torch::kBool));
  auto base_pass = [&](const torch::Tensor& e, const torch::Tensor& t, const torch::Tensor& p) { return g.masked.model->forward_embedded(e, t, p); };
  auto outside = [&](const torch::Tensor& e, const torch::Tensor& t, const torch::Tensor& p) {
    return r->forward_outside_guidance(*g.masked.model, e, t, p, in.signal);
  };
  const double scale = 4.0;
  const torch::Tensor guided_base = guided_logits_with(base_pass, in.emb, in.text, text_u, in.pad, scale);
  // Zero-initialised: the base's guided logits, bit for bit.
  EXPECT_TRUE(torch::equal(guided_logits_with(outside, in.emb, in.text, text_u, in.pad, scale), guided_base));
  // Trained (off zero): the base's guided logits plus the branch's change on the conditional pass
  // alone, at 1x, whatever the guidance scale; the same change guidance inside both passes does not give.
  for (auto& p : r->parameters()) p.add_(torch::randn_like(p) * 0.05);
  const torch::Tensor change = r->forward_embedded(*g.masked.model, in.emb, in.text, in.pad, in.signal) -
                               g.masked.model->forward_embedded(in.emb, in.text, in.pad);
  ASSERT_GT(change.abs().max().item<double>(), 1e-3);
  const torch::Tensor got = guided_logits_with(outside, in.emb, in.text, text_u, in.pad, scale);
  EXPECT_TRUE(torch::allclose(got, guided_base + change, 1e-4, 1e-4)) << (got - guided_base - change).abs().max().item<double>();
  auto inside = [&](const torch::Tensor& e, const torch::Tensor& t, const torch::Tensor& p) {
    return r->forward_embedded(*g.masked.model, e, t, p, in.signal.repeat({2, 1, 1}));
  };
  EXPECT_FALSE(torch::allclose(guided_logits_with(inside, in.emb, in.text, text_u, in.pad, scale), guided_base + change, 1e-4, 1e-4));
  // An unsteered sample keeps the base's guided logits exactly.
  const torch::Tensor steered = torch::tensor(std::vector<uint8_t>{1, 0}).to(torch::kBool);
  const torch::Tensor half = guided_logits_with(
      [&](const torch::Tensor& e, const torch::Tensor& t, const torch::Tensor& p) {
        return r->forward_outside_guidance(*g.masked.model, e, t, p, in.signal, steered);
      },
      in.emb, in.text, text_u, in.pad, scale);
  EXPECT_TRUE(torch::equal(half[1], guided_base[1]));
  EXPECT_FALSE(torch::allclose(half[0], guided_base[0], 1e-4, 1e-4));
  // Passes that are not whole copies of the signal's samples are an error, not a silent broadcast.
  EXPECT_THROW(r->forward_outside_guidance(*g.masked.model, torch::cat({in.emb, in.emb.narrow(0, 0, 1)}),
                                           torch::cat({in.text, in.text.narrow(0, 0, 1)}), torch::cat({in.pad, in.pad.narrow(0, 0, 1)}),
                                           in.signal),
               Error);
}

TEST(LogitsRegularizer, DesGradientThroughTheBranchMatchesFiniteDifferences) {
  Generator g = test::tiny_generator();
  LogitsRegularizer r = test::tiny_regularizer(g);
  {
    torch::NoGradGuard ng;  // off zero, so every parameter of the branch sees a gradient
    for (auto& p : r->parameters()) p.add_(torch::randn_like(p) * 0.05);
  }
  Inputs in = inputs(g, 6);
  in.emb = in.emb.detach(), in.text = in.text.detach();
  const torch::Tensor C0 = g.tokenizer.model->quantizer->codebook(0);
  torch::Tensor goal = torch::randn({2, 24, 22, 3}) * 0.3;
  torch::Tensor mask = torch::rand({2, 24, 22, 1}) < 0.3;
  auto loss = [&] {
    torch::Tensor logits = r->forward_embedded(*g.masked.model, in.emb, in.text, in.pad, in.signal);
    torch::Tensor j = control::decode_joints(g.tokenizer, control::expected_embedding(logits, C0, 1.0, torch::Tensor(), in.pad));
    return ((j - goal).pow(2) * mask.to(torch::kFloat)).sum();
  };
  for (auto* p : {&r->zero_in->weight, &r->zero_out[0]->as<torch::nn::Linear>()->weight,
                  &r->signal_encoder[0]->as<torch::nn::Conv1d>()->weight}) {
    r->zero_grad();
    loss().backward();
    torch::Tensor grad = p->grad().clone().reshape({-1});
    torch::Tensor flat = p->data().view({-1});
    for (int64_t k : {grad.abs().argmax().item<int64_t>(), int64_t(3)}) {
      const double h = 1e-2, before = flat[k].item<double>();
      double up, down;
      {
        torch::NoGradGuard ng;
        flat[k] = before + h;
        up = loss().item<double>();
        flat[k] = before - h;
        down = loss().item<double>();
        flat[k] = before;
      }
      const double fd = (up - down) / (2 * h), ad = grad[k].item<double>();
      EXPECT_NEAR(ad, fd, 0.03 * std::abs(fd) + 1e-3) << "entry " << k;
    }
  }
}

TEST(LogitsRegularizer, ControlMasksAreDrawnAsTheMethodSays) {
  std::mt19937_64 rng(3);
  torch::Tensor pelvis = control::sample_control_mask({40, 12}, 40, control::ControlSampling::kPelvis, rng);
  EXPECT_EQ(pelvis.sum().item<int64_t>(), pelvis.select(2, 0).sum().item<int64_t>());  // the pelvis only
  EXPECT_FALSE(pelvis[1].narrow(0, 12, 28).any().item<bool>());                        // never past a clip's end
  int64_t seen_other = 0;
  for (int k = 0; k < 50; ++k) {
    torch::Tensor m = control::sample_control_mask({40}, 40, control::ControlSampling::kMixed, rng);
    const int64_t n = m.sum().item<int64_t>();
    EXPECT_GE(n, 1);
    EXPECT_LE(n, 40);
    int64_t on_six = 0;
    for (int j : kControlJoints) on_six += m.select(2, j).sum().item<int64_t>();
    EXPECT_EQ(on_six, n);  // only the six joints
    seen_other += n - m.select(2, 0).sum().item<int64_t>();
  }
  EXPECT_GT(seen_other, 0);
}

TEST(EvalRegularizer, AZeroInitialisedBranchSteersNoColumnAndAMissingOneIsNamed) {
  if (!std::filesystem::exists(test::sample_dir())) GTEST_SKIP() << "no data";
  auto dir = test::temp_dir("eval_regularizer");
  const MotionData data = MotionData::load(test::build_sample_dataset(dir));
  Generator g = test::tiny_generator();
  g.regularizer.model = test::tiny_regularizer(g);
  g.regularizer.meta = {{"sampling", "pelvis"}};
  evaluation::RegularizerSteeringOptions o;
  o.split = "train";
  o.mask_ratios = {1.0, 0.5};
  o.batches = 2;
  o.batch = 4;
  o.progress = false;
  const evaluation::RegularizerSteering r = evaluation::measure_regularizer_steering(g, data, g.masked.vocab, o);
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.sampling, "pelvis");
  for (const auto& row : r.rows) {
    // The same logits draw the same tokens in every column, so a branch at zero changes no figure.
    EXPECT_GT(row.base_cm, 0);
    EXPECT_EQ(row.steered_cm, row.base_cm);
    EXPECT_EQ(row.guided_inside_cm, row.guided_base_cm);
    EXPECT_EQ(row.guided_outside_cm, row.guided_base_cm);
  }
  EXPECT_EQ(r.to_json()["rows"].size(), 2u);
  // Off zero, the branch moves the figures.
  for (auto& p : g.regularizer.model->parameters()) p.data().add_(torch::randn_like(p) * 0.05);
  const evaluation::RegularizerSteering moved = evaluation::measure_regularizer_steering(g, data, g.masked.vocab, o);
  EXPECT_NE(moved.rows[0].steered_cm, moved.rows[0].base_cm);
  EXPECT_EQ(moved.rows[0].base_cm, r.rows[0].base_cm);  // the base's column does not depend on the branch
  // A model folder without control.ckpt is refused with the file it lacks.
  evaluation::EvalRegularizerJob job;
  job.model = dir / "no_model";
  job.data = dir / "built";
  EXPECT_NE(job.Validate().find("control.ckpt"), std::string::npos);
  o.mask_ratios = {1.5};
  EXPECT_NE(o.Validate().find("--mask-ratios"), std::string::npos);
}

TEST(TrainControl, TrainingOnRealClipsLowersTheMotionLoss) {
  if (!std::filesystem::exists(test::sample_dir())) GTEST_SKIP() << "no data";
  auto dir = test::temp_dir("train_control");
  TrainTokenizerJob tj = test::tiny_tokenizer_job(test::build_sample_dataset(dir), dir / "run", 200);
  tj.opt.lr = 2e-3;
  tj.Run();
  TrainTransformerJob mj;
  mj.opt = tj.opt;
  mj.opt.iterations = 20;
  mj.tokenizer = dir / "run" / "tokenizer.ckpt";
  mj.cfg = test::tiny_transformer(2);
  mj.Run();
  control::TrainRegularizerJob cj;
  cj.opt = tj.opt;
  cj.opt.iterations = 1;
  cj.opt.lr = 3e-3;
  cj.opt.warmup = 0;
  cj.opt.out = dir / "c1";
  cj.tokenizer = dir / "run" / "tokenizer.ckpt";
  cj.t2m = dir / "run" / "t2m.ckpt";
  cj.alpha = 0.1;
  const double before = cj.Run().last("val_l1_cm");
  cj.opt.iterations = 150;
  cj.opt.out = dir / "c60";
  const double after = cj.Run().last("val_l1_cm");
  EXPECT_LT(after, before * 0.9) << before << " -> " << after;
  std::cerr << "val L1 " << before << " -> " << after << " cm\n";
  // The checkpoint loads back as what was trained, and another kind is an error.
  LoadedRegularizer l = load_regularizer(dir / "c60" / "control.ckpt");
  EXPECT_EQ(l.model->config().base.d_model, test::tiny_transformer(2).d_model);
  EXPECT_THROW(load_regularizer(dir / "run" / "t2m.ckpt"), Error);
  // It loads over the masked transformer it was trained over, and over no other.
  LoadedMaskTransformer base = load_mask_transformer(dir / "run" / "t2m.ckpt");
  EXPECT_NO_THROW(check_regularizer_base(l, *base.model, dir / "c60" / "control.ckpt"));
  {
    torch::NoGradGuard ng;
    base.model->parameters().back().view(-1)[0].add_(1e-3);  // one weight of the base, moved
  }
  EXPECT_THROW(check_regularizer_base(l, *base.model, dir / "c60" / "control.ckpt"), Error);
  control::TrainRegularizerJob bad = cj;
  bad.alpha = 2;
  EXPECT_NE(bad.Validate().find("--alpha"), std::string::npos);
}

// Controlled generation takes the model folder's regularizer where the objectives give joint
// targets: at its zero initialisation the motion is bit-identical to the base's; a branch that has
// learnt something changes it; `--no-regularizer` and objectives without targets leave it out.
TEST(RegularizedGeneration, ZeroInitialisedItChangesNothingAndOnlyJointTargetsEngageIt) {
  Generator g = test::tiny_generator();
  control::ControlledGenerator cg(g);
  GenerateOptions opt;
  opt.seed = 7;
  const int F = 32;
  std::vector<GenerateRequest> reqs{{"a person walks forward", F}, {"a person runs", F}};
  control::JointTargets t{torch::zeros({2, F, 22, 3}), torch::zeros({2, F, 22}, torch::kBool)};
  for (int f : {4, 12, 20, 28}) {
    t.position[0][f][0] = torch::tensor({0.02f * float(f), 0.9f, 0.05f * float(f)});
    t.mask[0][f][0] = true;
    t.position[1][f][15] = torch::tensor({0.0f, 1.6f, 0.04f * float(f)});
    t.mask[1][f][15] = true;
  }
  control::ControlSchedule s;
  s.final_iterations = 10;
  s.fit_rounds = 0;
  s.refinement.iterations = 0;
  const std::vector<control::JointObjective> targets{control::joint_control_objective(t, 0.01)};
  auto xyz = [](const std::vector<control::ControlledMotion>& m) {
    std::vector<std::vector<float>> v;
    for (const auto& x : m) v.push_back(x.motion.joints.xyz);
    return v;
  };
  auto plain = cg.generate(reqs, opt, s, targets);
  EXPECT_FALSE(plain[0].report.regularized);
  g.regularizer.model = test::tiny_regularizer(g);
  auto zero = cg.generate(reqs, opt, s, targets);
  EXPECT_TRUE(zero[0].report.regularized);
  EXPECT_NE(zero[0].report.one_line().find("Logits Regularizer"), std::string::npos);
  EXPECT_TRUE(zero[0].report.to_json()["regularizer"].get<bool>());
  EXPECT_EQ(xyz(zero), xyz(plain));
  {
    torch::NoGradGuard ng;
    torch::manual_seed(3);
    g.regularizer.model->zero_in->weight.normal_(0, 0.5);
    for (auto& l : *g.regularizer.model->zero_out) l->as<torch::nn::Linear>()->weight.normal_(0, 0.5);
  }
  auto steered = cg.generate(reqs, opt, s, targets);
  EXPECT_NE(steered[0].motion.joints.xyz, plain[0].motion.joints.xyz);
  EXPECT_NE(steered[1].motion.joints.xyz, plain[1].motion.joints.xyz);
  // Trained on pelvis control alone, it is shown the pelvis only: the sample whose only target is
  // the head unmasks as the base does, beside one it steers in the same batch.
  g.regularizer.meta = {{"sampling", "pelvis"}};
  auto pelvis = cg.generate(reqs, opt, s, targets);
  EXPECT_TRUE(pelvis[0].report.regularized);
  EXPECT_EQ(pelvis[0].motion.joints.xyz, steered[0].motion.joints.xyz);
  EXPECT_EQ(pelvis[1].motion.joints.xyz, plain[1].motion.joints.xyz);
  g.regularizer.meta = nlohmann::json::object();
  // The same targets as a planned route steer it only when asked to.
  std::vector<control::JointObjective> planned = targets;
  planned[0].planned_targets = true;
  auto unplanned = cg.generate(reqs, opt, s, planned);
  EXPECT_FALSE(unplanned[0].report.regularized);
  EXPECT_EQ(xyz(unplanned), xyz(plain));
  s.regularizer_on_routes = true;
  EXPECT_EQ(xyz(cg.generate(reqs, opt, s, planned)), xyz(steered));
  s.regularizer_on_routes = false;
  s.regularizer = false;
  auto off = cg.generate(reqs, opt, s, targets);
  EXPECT_FALSE(off[0].report.regularized);
  EXPECT_EQ(xyz(off), xyz(plain));
  // A bound, not a place: no targets for the signal, so the base alone unmasks.
  s.regularizer = true;
  const std::vector<control::JointObjective> bound{control::loss_objective(
      "head low", [](const torch::Tensor& j) { return torch::relu(j.select(2, 15).select(-1, 1) - 1.0).mean(1); })};
  auto with = cg.generate(reqs, opt, s, bound);
  EXPECT_FALSE(with[0].report.regularized);
  g.regularizer.model = nullptr;
  EXPECT_EQ(xyz(with), xyz(cg.generate(reqs, opt, s, bound)));
}
