// The masked motion core at tiny sizes: shapes, loss falls, the masking schedule against its
// closed form, CFG at scale 1 against a separate conditional pass, checkpoint round trip and its
// errors, determinism per seed.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <limits>

#include <fstream>

#include "maskctl/core/error.hpp"
#include "maskctl/features/bone_lengths.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/features/recover.hpp"
#include "maskctl/model/checkpoint.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/model/train_tokenizer.hpp"
#include "maskctl/model/train_transformer.hpp"
#include "maskctl/features/humanml3d.hpp"
#include "maskctl/skeleton/smpl22.hpp"
#include "test_util.hpp"
#include "tiny_model.hpp"

using namespace maskctl;
using namespace maskctl::model;

using namespace maskctl::test;

TEST(Tokenizer, ShapesOfEncodeDecodeAndForward) {
  Tokenizer tok(tiny_tokenizer());
  tok->eval();
  torch::Tensor x = smooth_features(2, 32);
  torch::Tensor codes = tok->encode(x);
  ASSERT_EQ(codes.sizes(), (std::vector<int64_t>{2, 8, 3}));
  EXPECT_GE(codes.min().item<int64_t>(), 0);
  EXPECT_LT(codes.max().item<int64_t>(), 16);
  EXPECT_EQ(tok->decode(codes).sizes(), (std::vector<int64_t>{2, 32, 263}));
  EXPECT_EQ(tok->forward(x).recon.sizes(), x.sizes());
}

TEST(Tokenizer, EmbeddingOfCodesIsTheSumOfCodebookRows) {
  Tokenizer tok(tiny_tokenizer());
  tok->eval();
  torch::Tensor codes = torch::tensor({3, 5, -1}, torch::kLong).view({1, 1, 3});
  torch::Tensor e = tok->quantizer->embed(codes).squeeze();  // [D]
  torch::Tensor hand = tok->quantizer->codebook(0)[3] + tok->quantizer->codebook(1)[5];  // layer 2 dropped (-1)
  EXPECT_TRUE(torch::allclose(e, hand, 1e-6, 1e-6));
}

TEST(Tokenizer, ReconstructionLossFallsWhenTrained) {
  torch::manual_seed(5);
  Tokenizer tok(tiny_tokenizer());
  torch::optim::Adam adam(tok->parameters(), 3e-3);
  torch::Tensor x = smooth_features(4, 32);
  double first = 0, last = 0;
  for (int i = 0; i < 60; ++i) {
    auto out = tok->forward(x);
    torch::Tensor loss = torch::smooth_l1_loss(out.recon, x) + 0.02 * out.commit;
    adam.zero_grad();
    loss.backward();
    adam.step();
    if (i == 0) first = loss.item<double>();
    last = loss.item<double>();
  }
  EXPECT_LT(last, 0.7 * first) << "first " << first << " last " << last;
}

TEST(Tokenizer, PlantedFootSpeedAveragesTheHorizontalSpeedOverPlantedRows) {
  // 4 frames, 3 rows of steps. The left toe moves 3 cm in x and 4 cm in z per frame (5 cm
  // horizontal) and 7 cm up (ignored); the right ankle moves 1 cm in x. Every other foot joint stays.
  torch::Tensor j = torch::zeros({1, 4, 22, 3});
  for (int t = 0; t < 4; ++t) {
    j[0][t][smpl22::kLeftFoot] = torch::tensor({0.03f * t, 0.07f * t, 0.04f * t});
    j[0][t][smpl22::kRightAnkle] = torch::tensor({0.01f * t, 0.f, 0.f});
  }
  torch::Tensor f = torch::zeros({1, 4, 263});
  const int c = features::kContactBegin;  // channels: left ankle, left toe, right ankle, right toe
  f[0][0][c + 1] = 1;                      // left toe planted on step 0 -> 0.05
  f[0][1][c + 2] = 1;                      // right ankle planted on step 1 -> 0.01
  f[0][2][c + 0] = 1;                      // left ankle planted on step 2 -> 0
  f[0][3][c + 1] = 1;                      // row 3 has no step after it: not counted
  EXPECT_NEAR(planted_foot_speed(j, f).item<double>(), (0.05 + 0.01 + 0.0) / 3, 1e-5);  // sqrt(1e-10) guard at rest
  EXPECT_EQ(planted_foot_speed(j, torch::zeros({1, 4, 263})).item<double>(), 0.0);
  // Differentiable: the gradient reaches the planted toe.
  torch::Tensor jg = j.clone().requires_grad_(true);
  planted_foot_speed(jg, f).backward();
  EXPECT_GT(jg.grad()[0][1][smpl22::kLeftFoot].abs().sum().item<double>(), 0);
}

TEST(Tokenizer, DecoderOnlyTrainingKeepsEveryCodeAndChangesTheDecoder) {
  if (!std::filesystem::exists(sample_dir())) GTEST_SKIP() << "no data";
  auto dir = temp_dir("decoder_only");
  TrainTokenizerJob start = tiny_tokenizer_job(build_sample_dataset(dir), dir / "start", 3);
  start.opt.eval_every = 3;
  start.Run();
  TrainTokenizerJob fine = start;
  fine.opt.out = dir / "fine";
  fine.opt.lr = 1e-2;
  fine.init = dir / "start" / "tokenizer.ckpt";
  fine.decoder_only = true;
  fine.contact_weight = 1;
  fine.bone_weight = 1;
  fine.code_noise = 0.2;  // decoding corrupted codes trains the decoder, never the encoder
  fine.root_weight = 1;
  fine.Run();
  LoadedTokenizer a = load_tokenizer(dir / "start" / "tokenizer.ckpt"), b = load_tokenizer(dir / "fine" / "tokenizer.ckpt");
  a.model->eval();
  b.model->eval();
  torch::Tensor x = smooth_features(2, 32);
  EXPECT_TRUE(torch::equal(a.model->encode(x), b.model->encode(x)));
  EXPECT_FALSE(torch::allclose(a.model->forward(x).recon, b.model->forward(x).recon));
  TrainTokenizerJob bad = fine;
  bad.init.clear();
  EXPECT_NE(bad.Validate().find("--init"), std::string::npos);
}

TEST(Tokenizer, CorruptCodesReplacesTheGivenShareOfTheFirstHalfOnly) {
  // 10 sequences of 40 tokens x 6 layers, every code 7 (not a code of a 512-code book drawn
  // often: a replacement that draws 7 again is 1 in 512).
  torch::Tensor codes = torch::full({10, 40, 6}, 7, torch::kLong);
  std::mt19937_64 rng(3);
  torch::Tensor c = corrupt_codes(codes, 0.25, 512, rng);
  EXPECT_TRUE(torch::equal(codes, torch::full({10, 40, 6}, 7, torch::kLong)));  // input untouched
  EXPECT_TRUE(torch::equal(c.narrow(0, 5, 5), codes.narrow(0, 5, 5)));           // second half kept
  const double changed = (c.narrow(0, 0, 5) != 7).sum().item<double>();
  // 1,200 Bernoulli(0.25 x 511/512) draws: mean 299.4, sd 15: 5 sd either side.
  EXPECT_NEAR(changed, 1200 * 0.25 * 511 / 512, 75);
  EXPECT_GE(c.min().item<int64_t>(), 0);
  EXPECT_LT(c.max().item<int64_t>(), 512);
  EXPECT_TRUE(torch::equal(corrupt_codes(codes, 0.0, 512, rng), codes));
  EXPECT_FALSE(torch::equal(corrupt_codes(codes, 1.0, 512, rng).narrow(0, 0, 5), codes.narrow(0, 0, 5)));
}

TEST(Tokenizer, BoneLossAndCodeNoiseAreValidated) {
  TrainTokenizerJob j;
  j.opt.data = "d";
  j.opt.out = "o";
  j.code_noise = 0.1;
  EXPECT_NE(j.Validate().find("--code-noise needs --decoder-only"), std::string::npos);
  j.code_noise = 1.5;
  EXPECT_NE(j.Validate().find("--code-noise must be in [0, 1]"), std::string::npos);
  j.code_noise = 0;
  j.bone_weight = -1;
  EXPECT_NE(j.Validate().find("--bone-weight"), std::string::npos);
  j.bone_weight = 0;
  j.root_weight = -1;
  EXPECT_NE(j.Validate().find("--root-weight"), std::string::npos);
}

TEST(Features, BoneLengthsAreTheDistancesToEachJointsParent) {
  // Joint k at (k, 2k, 0), so a bone is sqrt(5) x its index gap: left hip (1) from pelvis (0) is
  // sqrt(1 + 4); the head (15) from the neck (12) is sqrt(9 + 36).
  torch::Tensor j = torch::zeros({1, 2, 22, 3});
  for (int k = 0; k < 22; ++k) j[0][1][k] = torch::tensor({float(k), 2.f * k, 0.f});
  torch::Tensor len = features::bone_lengths(j);
  ASSERT_EQ(len.sizes(), (std::vector<int64_t>{1, 2, 21}));
  EXPECT_NEAR(len[0][0][0].item<double>(), 1e-6, 1e-6);  // frame 0: all joints at the origin (the epsilon)
  EXPECT_NEAR(len[0][1][0].item<double>(), std::sqrt(5.0), 1e-5);
  EXPECT_NEAR(len[0][1][15 - 1].item<double>(), std::sqrt(45.0), 1e-5);
  ASSERT_EQ(smpl22::kParents[15], 12);
}

TEST(TrainTransformer, InitStartsFromTheCheckpointsWeightsWithTheNewDropout) {
  if (!std::filesystem::exists(sample_dir())) GTEST_SKIP() << "no data";
  auto dir = temp_dir("transformer_init");
  TrainTokenizerJob tj = tiny_tokenizer_job(build_sample_dataset(dir), dir / "tok", 2);
  tj.Run();
  TrainTransformerJob start;
  start.kind = TrainTransformerJob::Kind::kResidual;
  start.opt = tj.opt;
  start.opt.out = dir / "start";
  start.opt.lr = 1e-2;
  start.tokenizer = dir / "tok" / "tokenizer.ckpt";
  start.cfg = tiny_transformer(2);
  start.Run();
  // One step at a learning rate too small to move a float: the weights are the checkpoint's.
  TrainTransformerJob fine = start;
  fine.opt.out = dir / "fine";
  fine.opt.iterations = 1;
  fine.opt.lr = 1e-20;
  fine.opt.warmup = 0;
  fine.init = dir / "start" / "residual.ckpt";
  fine.cfg.dropout = 0.3;
  fine.cfg.d_model = 999;  // ignored: the architecture is the checkpoint's
  fine.cfg.heads = 1;
  fine.Run();
  LoadedResidualTransformer a = load_residual_transformer(dir / "start" / "residual.ckpt"),
                            b = load_residual_transformer(dir / "fine" / "residual.ckpt");
  EXPECT_DOUBLE_EQ(b.model->config().dropout, 0.3);
  EXPECT_EQ(b.model->config().d_model, a.model->config().d_model);
  auto pa = a.model->named_parameters(true);
  for (auto& p : b.model->named_parameters(true)) EXPECT_TRUE(torch::allclose(p.value(), pa[p.key()], 0, 1e-7)) << p.key();
  // A fresh start from the same seed gives other weights, so the test can tell the two apart.
  TrainTransformerJob fresh = fine;
  fresh.init.clear();
  fresh.cfg = start.cfg;
  fresh.opt.out = dir / "fresh";
  fresh.opt.seed = 99;
  fresh.Run();
  LoadedResidualTransformer c = load_residual_transformer(dir / "fresh" / "residual.ckpt");
  bool all_same = true;
  for (auto& p : c.model->named_parameters(true)) all_same = all_same && torch::allclose(p.value(), pa[p.key()], 0, 1e-7);
  EXPECT_FALSE(all_same);
  TrainTransformerJob bad = fine;
  bad.init = dir / "missing.ckpt";
  EXPECT_NE(bad.Validate().find("--init"), std::string::npos);
  bad.init = dir / "tok" / "tokenizer.ckpt";  // another stage's checkpoint is an error, not garbage
  try {
    bad.Run();
    FAIL() << "a tokenizer checkpoint started a residual transformer";
  } catch (const Error& e) {
    // Said by its kind, not by the first field the other kind lacks.
    EXPECT_NE(std::string(e.what()).find("holds a 'tokenizer' model, a 'residual' model was expected"), std::string::npos) << e.what();
  }
}

TEST(TrainTransformer, ShapeSettingsAreRefusedBeforeAnyDivisionByThem) {
  TrainTransformerJob j;
  j.opt.data = "unused";
  j.opt.out = "unused";
  j.tokenizer = "tokenizer.ckpt";
  ASSERT_EQ(j.Validate(), "");
  TrainTransformerJob z = j;
  z.cfg.heads = 0;  // d_model % 0 was a SIGFPE
  EXPECT_NE(z.Validate().find("--heads must be in 1..64"), std::string::npos) << z.Validate();
  z = j;
  z.cfg.ff = 0;
  EXPECT_NE(z.Validate().find("--ff"), std::string::npos);
  z = j;
  z.cond_drop = 2;
  EXPECT_NE(z.Validate().find("--cond-drop must be in [0, 1]"), std::string::npos);
  z.cond_drop = -1;  // the default: chosen per kind
  EXPECT_EQ(z.Validate(), "");
}

TEST(TrainTransformer, ItRecordsItsTokenizersCodesAndAFolderWithAnotherTokenizerIsRefused) {
  if (!std::filesystem::exists(sample_dir())) GTEST_SKIP() << "no data";
  auto dir = temp_dir("transformer_codes");
  TrainTokenizerJob tj = tiny_tokenizer_job(build_sample_dataset(dir), dir / "tok", 2);
  tj.Run();
  TrainTransformerJob mj;
  mj.opt = tj.opt;
  mj.opt.out = dir / "t2m";
  mj.opt.iterations = 1;
  mj.tokenizer = dir / "tok" / "tokenizer.ckpt";
  mj.cfg = tiny_transformer(2);
  mj.Run();
  LoadedTokenizer tok = load_tokenizer(dir / "tok" / "tokenizer.ckpt");
  LoadedMaskTransformer t2m = load_mask_transformer(dir / "t2m" / "t2m.ckpt");
  ASSERT_TRUE(t2m.meta.contains("code_fingerprint"));
  EXPECT_NO_THROW(check_transformer_codes(t2m.meta, t2m.model->config(), *tok.model, dir / "t2m" / "t2m.ckpt"));
  torch::NoGradGuard ng;
  // A decoder-only fine-tune keeps every code's meaning: still accepted.
  for (auto& p : tok.model->decoder_parameters()) p.add_(0.01);
  EXPECT_NO_THROW(check_transformer_codes(t2m.meta, t2m.model->config(), *tok.model, dir / "t2m" / "t2m.ckpt"));
  // One codebook entry moved: the codes mean other motion, and the error names file and key.
  tok.model->quantizer->codebook(1)[3][0].add_(1e-3);
  try {
    check_transformer_codes(t2m.meta, t2m.model->config(), *tok.model, dir / "t2m" / "t2m.ckpt");
    FAIL() << "another tokenizer's codes were accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("t2m.ckpt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("code_fingerprint"), std::string::npos) << e.what();
  }
  // A checkpoint from before the field is judged on its shapes alone.
  nlohmann::json legacy = t2m.meta;
  legacy.erase("code_fingerprint");
  EXPECT_NO_THROW(check_transformer_codes(legacy, t2m.model->config(), *tok.model, dir / "t2m" / "t2m.ckpt"));
}

TEST(MaskTransformer, LossFallsOnAFixedBatch) {
  torch::manual_seed(2);
  MaskTransformer m(tiny_transformer(8));
  torch::optim::Adam adam(m->parameters(), 2e-3);
  torch::Tensor ids = torch::randint(16, {4, 10}, torch::kLong);
  torch::Tensor pad = torch::zeros({4, 10}, torch::kBool);
  torch::Tensor words = torch::tensor({2, 3, 4, 0, 2, 5, 0, 0, 3, 3, 6, 0, 7, 2, 0, 0}, torch::kLong).view({4, 4});
  torch::Tensor masked = torch::full({4, 10}, m->config().mask_id(), torch::kLong);
  double first = 0, last = 0;
  for (int i = 0; i < 80; ++i) {
    torch::Tensor text = m->text_feature(words, torch::zeros({4}, torch::kBool));
    torch::Tensor loss = torch::nn::functional::cross_entropy(m->forward(masked, text, pad).reshape({-1, 16}), ids.reshape({-1}));
    adam.zero_grad();
    loss.backward();
    adam.step();
    if (i == 0) first = loss.item<double>();
    last = loss.item<double>();
  }
  EXPECT_LT(last, 0.5 * first) << "first " << first << " last " << last;
}

TEST(MaskingSchedule, CosineCountsMatchTheClosedForm) {
  // n * cos(pi/2 * s/9), rounded, at least 1, for n = 50: 50, 49, 47, 43, 38, 32, 25, 17, 9, 1 (by hand).
  const std::vector<int64_t> hand = {50, 49, 47, 43, 38, 32, 25, 17, 9, 1};
  for (int s = 0; s < 10; ++s) EXPECT_EQ(masked_after(s, 10, 50), hand[size_t(s)]) << "step " << s;
  EXPECT_EQ(masked_after(0, 1, 5), 1);
}

TEST(MaskingSchedule, TrainingMaskNeverTouchesPaddingAndAveragesTwoOverPi) {
  torch::manual_seed(9);
  const int64_t B = 4000, M = 20;
  torch::Tensor ids = torch::randint(16, {B, M}, torch::kLong);
  torch::Tensor lengths = torch::randint(1, M + 1, {B}, torch::kLong);
  torch::Tensor pad = torch::arange(M).unsqueeze(0) >= lengths.unsqueeze(1);
  auto [input, target] = mask_tokens(ids, pad, lengths, 16, 16);
  EXPECT_FALSE((target & pad).any().item<bool>());
  EXPECT_TRUE(((target.sum(1)) >= 1).all().item<bool>());
  EXPECT_TRUE((input.masked_select(~target) == ids.masked_select(~target)).all().item<bool>());
  // E[cos(pi/2 u)] = 2/pi for u ~ U(0, 1); rounding and the minimum of one move it slightly.
  double frac = (target.sum(1).to(torch::kDouble) / lengths.to(torch::kDouble)).mean().item<double>();
  EXPECT_NEAR(frac, 2.0 / M_PI, 0.03);
  // Of the targets, ~10% random ids, ~79% [MASK], the rest left as they were.
  double mask_share = (input.masked_select(target) == 16).to(torch::kDouble).mean().item<double>();
  EXPECT_NEAR(mask_share, 0.9 * 0.88, 0.02);
}

TEST(TrainTransformer, LabelSmoothingMixesTheTargetsLossWithTheMeanOverCodes) {
  // Logits (0, ln 2, ln 5) over 3 codes: p = (1, 2, 5) / 8, by hand. Target code 1:
  // -log p1 = ln 4; mean over codes of -log p = (ln 8 + ln 4 + ln 1.6) / 3.
  torch::Tensor logits = torch::tensor({0.0, std::log(2.0), std::log(5.0)}, torch::kDouble).view({1, 3});
  torch::Tensor target = torch::tensor({1}, torch::kLong);
  const double nll = std::log(4.0), uniform = (std::log(8.0) + std::log(4.0) + std::log(1.6)) / 3;
  EXPECT_NEAR(token_cross_entropy(logits, target, 0.0).item<double>(), nll, 1e-12);
  EXPECT_NEAR(token_cross_entropy(logits, target, 0.1).item<double>(), 0.9 * nll + 0.1 * uniform, 1e-12);
  TrainTransformerJob j;
  j.tokenizer = "t.ckpt";
  j.opt.data = "d";
  j.opt.out = "o";
  j.label_smoothing = 1.0;
  EXPECT_NE(j.Validate().find("--label-smoothing"), std::string::npos);
}

TEST(ClassifierFreeGuidance, ScaleOneEqualsTheConditionalPassAndScaleMixesLinearly) {
  Generator g = tiny_generator();
  auto& m = g.masked.model;
  torch::NoGradGuard ng;
  torch::Tensor words = torch::tensor({2, 3, 4, 5, 2, 6, 0, 0}, torch::kLong).view({2, 4});
  torch::Tensor keep = torch::zeros({2}, torch::kBool), drop = torch::ones({2}, torch::kBool);
  torch::Tensor tc = m->text_feature(words, keep), tu = m->text_feature(words, drop);
  torch::Tensor ids = torch::randint(16, {2, 6}, torch::kLong);
  torch::Tensor pad = torch::zeros({2, 6}, torch::kBool);
  pad[1].narrow(0, 4, 2).fill_(true);
  torch::Tensor cond = m->forward(ids, tc, pad), unc = m->forward(ids, tu, pad);
  EXPECT_TRUE(torch::allclose(guided_logits(m, ids, tc, tu, pad, 1.0), cond, 1e-5, 1e-5));
  // The batched two-pass path (scale != 1) against the separate passes.
  EXPECT_TRUE(torch::allclose(guided_logits(m, ids, tc, tu, pad, 3.0), unc + 3.0 * (cond - unc), 1e-4, 1e-4));
  EXPECT_TRUE(torch::allclose(guided_logits(m, ids, tc, tu, pad, 0.0), unc, 1e-5, 1e-5));
}

TEST(Generator, SameSeedIsBitIdenticalAndAnotherSeedDiffers) {
  Generator g = tiny_generator();
  GenerateOptions o;
  o.seed = 42;
  std::vector<GenerateRequest> req{{"a person walks forward", 40}, {"a person runs", 24}};
  auto a = g.generate(req, o), b = g.generate(req, o);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].joints.frames, 40);
  EXPECT_EQ(a[1].joints.frames, 24);
  for (size_t i = 0; i < 2; ++i) EXPECT_EQ(a[i].joints.xyz, b[i].joints.xyz);
  o.seed = 43;
  auto c = g.generate(req, o);
  EXPECT_FALSE(torch::equal(a[0].codes, c[0].codes));
  EXPECT_NE(a[0].joints.xyz, c[0].joints.xyz);
}

// CFG chosen per use (generate_options.hpp): left unset, the MaskGIT loop of plain generation
// guides at 3. Its last logits are the 3's bit for bit and not the 4's (the tiny model's two passes
// differ too little to move its drawn codes, but they do differ).
TEST(Generator, AnUnsetGuidanceScaleIsTheTextAloneOne) {
  Generator g = tiny_generator();
  GenerateOptions o;
  ASSERT_FALSE(o.cfg.has_value());
  std::vector<GenerateRequest> req{{"a person walks forward", 40}, {"a person runs", 24}};
  EncodedPrompts p = encode_prompts(g.masked, req);
  auto logits = [&](std::optional<double> cfg) {
    o.cfg = cfg;
    at::Generator rng = at::detail::createCPUGenerator(3);
    return unmask_tokens(g.masked.model, p, {10, 6}, o, rng).logits;
  };
  const torch::Tensor unset = logits(std::nullopt);
  EXPECT_TRUE(torch::equal(unset, logits(3.0)));
  EXPECT_FALSE(torch::equal(unset, logits(4.0)));
  o.cfg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(g.generate(req, o), Error);
}

TEST(Generator, ResidualLayersCutDecodesOnlyTheFirstLayersAndAllEqualsTheDefault) {
  Generator g = tiny_generator();
  const int64_t Q = g.masked.model->config().quantizers;
  ASSERT_GE(Q, 3);
  GenerateOptions o;
  o.seed = 7;
  o.fit_skeleton = false;
  std::vector<GenerateRequest> req{{"a person walks forward", 40}};
  auto all = g.generate(req, o);
  o.residual_layers = int(Q - 1);
  auto same = g.generate(req, o);
  EXPECT_TRUE(torch::equal(all[0].codes, same[0].codes));
  EXPECT_EQ(all[0].joints.xyz, same[0].joints.xyz);
  o.residual_layers = 1;
  auto cut = g.generate(req, o);
  // Layers 0 and 1 are drawn as before (same draws in the same order), the rest hold no code.
  torch::Tensor c = cut[0].codes;
  EXPECT_TRUE(torch::equal(c.narrow(1, 0, 2), all[0].codes.narrow(1, 0, 2)));
  EXPECT_TRUE((c.narrow(1, 2, Q - 2) == -1).all().item<bool>());
  // The motion is the decoder's on the first two layers alone, computed here independently.
  torch::NoGradGuard ng;
  torch::Tensor feat = g.tokenizer.norm.denormalise(g.tokenizer.model->decode(c.narrow(1, 0, 2).unsqueeze(0)));
  auto by_hand = features::joints_from_tensor(features::recover_joints(feat).squeeze(0));
  ASSERT_EQ(by_hand.xyz.size(), cut[0].joints.xyz.size());
  for (size_t i = 0; i < by_hand.xyz.size(); ++i) EXPECT_NEAR(by_hand.xyz[i], cut[0].joints.xyz[i], 1e-6);
  EXPECT_NE(cut[0].joints.xyz, all[0].joints.xyz);
}

TEST(MaskGit, HooksSeeTheScheduleAndTheirLogitsDecideTheTokens) {
  Generator g = tiny_generator();
  GenerateOptions o;
  o.steps = 5;
  std::vector<GenerateRequest> req{{"a person walks forward", 40}, {"a person runs", 24}};
  EncodedPrompts p = encode_prompts(g.masked, req);
  const std::vector<int64_t> tokens{10, 6};
  std::vector<std::vector<int64_t>> masked_counts;
  int after = 0;
  UnmaskingHooks h;
  h.embed = [&](const torch::Tensor& ids, const torch::Tensor& is_mask) {
    masked_counts.push_back({is_mask[0].sum().item<int64_t>(), is_mask[1].sum().item<int64_t>()});
    EXPECT_FALSE(is_mask[1].narrow(0, 6, 4).any().item<bool>()) << "a pad position was masked";
    return g.masked.model->embed(ids);
  };
  // Every logit but code 7's far below: top-k and sampling can only draw 7.
  h.logits = [](torch::Tensor& l) { l = torch::full_like(l, -1e4).index_fill_(-1, torch::tensor({int64_t(7)}), 1e4); };
  h.after_step = [&](const torch::Tensor&) { ++after; };
  at::Generator rng = at::detail::createCPUGenerator(3);
  UnmaskedTokens u = unmask_tokens(g.masked.model, p, tokens, o, rng, h);
  ASSERT_EQ(masked_counts.size(), 5u);
  EXPECT_EQ(after, 5);
  for (int s = 0; s < 5; ++s) {  // the cosine schedule, per sample's own length
    EXPECT_EQ(masked_counts[size_t(s)][0], masked_after(s, 5, 10)) << "step " << s;
    EXPECT_EQ(masked_counts[size_t(s)][1], masked_after(s, 5, 6)) << "step " << s;
  }
  EXPECT_TRUE(torch::equal(u.ids[0], torch::full({10}, 7, torch::kLong)));
  EXPECT_TRUE(torch::equal(u.ids[1].narrow(0, 0, 6), torch::full({6}, 7, torch::kLong)));
  EXPECT_TRUE(torch::equal(u.ids[1].narrow(0, 6, 4), torch::full({4}, g.masked.model->config().pad_id(), torch::kLong)));
  EXPECT_EQ(top_k_count(0.9, 512), 52);  // ceil(0.1 * 512)
  EXPECT_EQ(top_k_count(1.0, 512), 1);
}

TEST(Generator, LengthLimitsComeFromTheModel) {
  Generator g = tiny_generator();
  EXPECT_EQ(g.max_frames(), kFramesPerToken * g.masked.model->config().max_tokens);
  EXPECT_EQ(g.check_frames(kMinFrames), "");
  EXPECT_EQ(g.check_frames(g.max_frames()), "");
  EXPECT_NE(g.check_frames(g.max_frames() + 1).find("found " + std::to_string(g.max_frames() + 1)), std::string::npos);
  EXPECT_NE(g.check_frames(3), "");
  EXPECT_EQ(kMaxFrames, 196);  // the shipped architecture: 49 tokens of 4 frames, HumanML3D's longest motion
}

TEST(Generator, UnknownWordIsReportedNotFatal) {
  Generator g = tiny_generator();
  // Not a word WordNet knows either ("moonwalks" is: WordNet reads it as a known word).
  auto out = g.generate({{"a person zorbles forward", 16}}, GenerateOptions{});
  ASSERT_EQ(out[0].unknown_words.size(), 1u);
  EXPECT_EQ(out[0].unknown_words[0], "zorbles");
  EXPECT_EQ(out[0].joints.frames, 16);
}

TEST(Checkpoint, RoundTripRestoresEveryParameterAndBuffer) {
  auto dir = test::temp_dir("ckpt");
  torch::manual_seed(1);
  Tokenizer a(tiny_tokenizer());
  a->forward(smooth_features(2, 16));  // initialises the EMA codebooks (buffers)
  save_checkpoint(dir / "t.ckpt", "tokenizer", {{"config", tiny_tokenizer().to_json()}, {"step", 7}}, *a);
  torch::manual_seed(2);
  Tokenizer b(tiny_tokenizer());
  auto l = load_checkpoint(dir / "t.ckpt", "tokenizer", tiny_tokenizer().to_json(), *b);
  EXPECT_EQ(l.meta["step"], 7);
  auto pa = a->named_parameters(), pb = b->named_parameters();
  for (const auto& kv : pa) EXPECT_TRUE(torch::equal(kv.value(), pb[kv.key()])) << kv.key();
  auto ba = a->named_buffers(), bb = b->named_buffers();
  for (const auto& kv : ba) EXPECT_TRUE(torch::equal(kv.value(), bb[kv.key()])) << kv.key();
}

TEST(Checkpoint, TruncatedCorruptWrongKindAndWrongConfigAreErrors) {
  auto dir = test::temp_dir("ckpt_bad");
  Tokenizer a(tiny_tokenizer());
  save_checkpoint(dir / "t.ckpt", "tokenizer", {{"config", tiny_tokenizer().to_json()}}, *a);
  std::string bytes;
  {
    std::ifstream f(dir / "t.ckpt", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  auto expect_error = [&](const std::string& data, const std::string& kind, const TokenizerConfig& cfg, const std::string& needle) {
    std::ofstream(dir / "x.ckpt", std::ios::binary) << data;
    Tokenizer b(cfg);
    try {
      load_checkpoint(dir / "x.ckpt", kind, cfg.to_json(), *b);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("x.ckpt"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(bytes.substr(0, bytes.size() / 2), "tokenizer", tiny_tokenizer(), "");
  std::string flipped = bytes;
  flipped[flipped.size() - 100] ^= 0x5a;
  expect_error(flipped, "tokenizer", tiny_tokenizer(), "checksum");
  expect_error("not a checkpoint at all", "tokenizer", tiny_tokenizer(), "");
  expect_error(bytes, "t2m", tiny_tokenizer(), "t2m");
  TokenizerConfig other = tiny_tokenizer();
  other.codes = 32;
  expect_error(bytes, "tokenizer", other, "config");
}
