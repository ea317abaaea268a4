// The evaluation protocols over in-memory objects: a tiny random model and a tiny in-memory
// dataset of synthetic walks, so each protocol runs in seconds and its figures can be checked
// against what they must be (a motion against itself, hand-computed means, the sampler's rules).
#include <gtest/gtest.h>

#include <random>

#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/skeleton/smpl22.hpp"
#include "maskctl/evaluation/clip_sampler.hpp"
#include "maskctl/evaluation/generation_quality.hpp"
#include "maskctl/eval/text_motion_metrics.hpp"
#include "maskctl/evaluation/joint_control.hpp"
#include "maskctl/evaluation/learnt_quality.hpp"
#include "maskctl/evaluation/length_prediction.hpp"
#include "maskctl/evaluation/text_motion.hpp"
#include "maskctl/evaluation/tokenizer_reconstruction.hpp"
#include "maskctl/features/humanml3d.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/features/recover.hpp"
#include "test_util.hpp"
#include "tiny_model.hpp"

namespace maskctl::evaluation {
namespace {

// `n` synthetic walks per split (the k-th turning by a different amount, `rows` feature rows
// each) plus a mirrored copy of the first test clip and one test clip too short for anything.
model::MotionData tiny_dataset(int n = 6, int rows = 40) {
  model::MotionData d;
  d.norm = model::Normaliser::from_vectors(std::vector<float>(263, 0.f), std::vector<float>(263, 1.f));
  auto add = [&](const std::string& name, data::Split split, int r, double turn) {
    JointPositions j = test::synthetic_turn(r + 1, turn);
    std::vector<float> f = features::from_joints(features::canonicalize(j));
    model::MotionClip c;
    c.name = name;
    c.split = split;
    c.captions = {"a person walks forward", "a person runs"};
    c.features = torch::from_blob(f.data(), {r, 263}, torch::kFloat).clone();
    c.joints = torch::from_blob(j.xyz.data(), {r + 1, 22, 3}, torch::kFloat).clone();
    d.clips.push_back(std::move(c));
  };
  for (auto split : {data::Split::kTrain, data::Split::kVal, data::Split::kTest})
    for (int k = 0; k < n; ++k) add(std::string(data::split_name(split)) + std::to_string(k), split, rows, 0.3 * k);
  add("test0#mirror", data::Split::kTest, rows, 0.0);
  add("short", data::Split::kTest, 10, 0.0);
  return d;
}

TEST(ClipSampler, OriginalsOfTheSplitLongEnoughShuffledBySeed) {
  model::MotionData d = tiny_dataset();
  ClipSampler s;  // test split, >= 24 rows, originals only
  auto pool = s.pool(d);
  ASSERT_EQ(pool.size(), 6u);
  for (int i : pool) EXPECT_EQ(d.clips[size_t(i)].name.rfind("test", 0), 0u) << d.clips[size_t(i)].name;
  s.originals_only = false;
  EXPECT_EQ(s.pool(d).size(), 7u);  // the mirror joins; the 10-row clip never does
  s.originals_only = true;
  s.count = 4;
  std::mt19937_64 a(5), b(5), c(6);
  auto x = s.draw(d, a), y = s.draw(d, b), z = s.draw(d, c);
  ASSERT_EQ(x.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(x[k].clip, y[k].clip);
    EXPECT_EQ(x[k].caption, y[k].caption);
    EXPECT_EQ(x[k].frames, 40);  // 41 joint frames, rounded down to whole tokens
  }
  bool differs = false;
  for (size_t k = 0; k < 4; ++k) differs |= x[k].clip != z[k].clip;
  EXPECT_TRUE(differs) << "another seed drew the same clips in the same order";
  s.whole_tokens = false;
  s.max_frames = 30;
  s.caption = CaptionPick::kFirst;
  std::mt19937_64 e(5);
  for (const auto& v : s.draw(d, e)) {
    EXPECT_EQ(v.frames, 30);
    EXPECT_EQ(v.caption, "a person walks forward");
  }
  s.split = "dev";
  EXPECT_NE(s.Validate(), "");
}

TEST(TokenizerReconstruction, MeansAreTheHandComputedOnesOverTheSplit) {
  model::MotionData d = tiny_dataset(2, 32);
  model::Generator g = test::tiny_generator();
  TokenizerReconstructionOptions o;
  o.progress = false;
  auto r = evaluate_tokenizer_reconstruction(g.tokenizer, d, o);
  EXPECT_EQ(r.clips, 4);  // two tests, the mirror, the 10-row clip (8 rows are enough here)
  EXPECT_EQ(r.frames, 32 + 32 + 32 + 8);
  // By hand: joints of the raw and reconstructed features, mean distance over frames and joints.
  torch::NoGradGuard ng;
  double sum = 0, skate = 0, bones = 0;
  int64_t frames = 0;
  for (const auto& c : d.clips) {
    if (c.split != data::Split::kTest) continue;
    const int rows = c.rows() / 4 * 4;
    torch::Tensor raw = c.features.narrow(0, 0, rows).unsqueeze(0);
    torch::Tensor rec = g.tokenizer.norm.denormalise(g.tokenizer.model->forward(g.tokenizer.norm.normalise(raw)).recon);
    torch::Tensor jg = features::recover_joints(raw).squeeze(0), jr = features::recover_joints(rec).squeeze(0);
    sum += (jg - jr).norm(2, -1).sum().item<double>();
    frames += jg.size(0);
    skate += eval::foot_skating_ratio(features::joints_from_tensor(jg));
    // Bones by hand: each child's distance to its parent per frame, the lower median over frames,
    // the largest relative departure from it over bones and frames.
    torch::Tensor child = jr.narrow(1, 1, 21).to(torch::kDouble), parent = jr.index({torch::indexing::Slice(), torch::tensor(std::vector<int64_t>(smpl22::kParents.begin() + 1, smpl22::kParents.end()))}).to(torch::kDouble);
    torch::Tensor len = (child - parent).norm(2, -1);                                      // [T, 21]
    torch::Tensor median = std::get<0>(len.sort(0)).select(0, (len.size(0) - 1) / 2).clamp_min(1e-4);
    bones += (len / median - 1).abs().max().item<double>();
  }
  EXPECT_NEAR(r.mpjpe_mm, 1000 * sum / double(frames * 22), 1e-6 * r.mpjpe_mm);
  EXPECT_NEAR(r.foot_skate_gt, skate / 4, 1e-9);
  EXPECT_GT(r.bone_change_recon, 0.01);  // random weights: the bones wobble
  EXPECT_NEAR(r.bone_change_recon, bones / 4, 1e-4 * bones);
  EXPECT_EQ(r.per_joint_mm.size(), 22u);
  EXPECT_NE(r.to_markdown("cmd", "machine").find("| MPJPE, global (mm) |"), std::string::npos);
  EXPECT_EQ(r.to_json()["clips"], 4);
}

TEST(TokenizerReconstruction, FewerQuantizersDecodeTheirCodesAloneAndAllEqualsTheFullPass) {
  model::MotionData d = tiny_dataset(2, 32);
  model::Generator g = test::tiny_generator();
  const int Q = g.tokenizer.model->config().quantizers;
  TokenizerReconstructionOptions o;
  o.progress = false;
  auto full = evaluate_tokenizer_reconstruction(g.tokenizer, d, o);
  o.quantizers = Q;
  EXPECT_NEAR(evaluate_tokenizer_reconstruction(g.tokenizer, d, o).mpjpe_mm, full.mpjpe_mm, 1e-4 * full.mpjpe_mm);
  o.quantizers = 1;
  auto one = evaluate_tokenizer_reconstruction(g.tokenizer, d, o);
  torch::NoGradGuard ng;
  double sum = 0;
  int64_t frames = 0;
  for (const auto& c : d.clips) {
    if (c.split != data::Split::kTest) continue;
    torch::Tensor raw = c.features.narrow(0, 0, c.rows() / 4 * 4).unsqueeze(0);
    torch::Tensor codes = g.tokenizer.model->encode(g.tokenizer.norm.normalise(raw)).narrow(2, 0, 1);
    torch::Tensor rec = g.tokenizer.norm.denormalise(g.tokenizer.model->decode(codes));
    torch::Tensor jg = features::recover_joints(raw).squeeze(0), jr = features::recover_joints(rec).squeeze(0);
    sum += (jg - jr).norm(2, -1).sum().item<double>();
    frames += jg.size(0);
  }
  EXPECT_NEAR(one.mpjpe_mm, 1000 * sum / double(frames * 22), 1e-6 * one.mpjpe_mm);
  EXPECT_NE(one.mpjpe_mm, full.mpjpe_mm);
  o.quantizers = Q + 1;
  EXPECT_THROW(evaluate_tokenizer_reconstruction(g.tokenizer, d, o), Error);
}

// The pelvis is recovered from the root channels alone (integrated heading and velocity, the
// height), so with all of them true its global error is exactly 0, and each part alone lowers
// it without reaching 0 on an untrained tokenizer.
TEST(TokenizerReconstruction, TrueRootChannelsPutThePelvisWhereTheGroundTruthIs) {
  model::MotionData d = tiny_dataset(2, 32);
  model::Generator g = test::tiny_generator();
  TokenizerReconstructionOptions o;
  o.progress = false;
  const double plain = evaluate_tokenizer_reconstruction(g.tokenizer, d, o).per_joint_mm[0];
  ASSERT_GT(plain, 1.0);
  o.true_root = TrueRoot::kAll;
  const auto all = evaluate_tokenizer_reconstruction(g.tokenizer, d, o);
  EXPECT_LT(all.per_joint_mm[0], 1e-3);
  EXPECT_EQ(all.to_json()["true_root"], "all");
  o.true_root = TrueRoot::kVelocity;
  const double velocity = evaluate_tokenizer_reconstruction(g.tokenizer, d, o).per_joint_mm[0];
  EXPECT_GT(velocity, 1e-3);
  EXPECT_NE(velocity, plain);
}

TEST(GenerationQuality, CountsClipsAndReproducesItsOwnSeed) {
  model::MotionData d = tiny_dataset();
  model::Generator g = test::tiny_generator();
  GenerationQualityOptions o;
  o.clips.count = 5;
  o.batch = 2;
  o.progress = false;
  auto a = evaluate_generation_quality(g, d, o), b = evaluate_generation_quality(g, d, o);
  EXPECT_EQ(a.samples, 5);
  EXPECT_EQ(a.fid_k, b.fid_k);
  EXPECT_EQ(a.foot_skate_gen, b.foot_skate_gen);
  EXPECT_GE(a.fid_k, 0);
  EXPECT_GT(a.ms_per_sample, 0);
  // Ground-truth foot skating by hand: the drawn clips at the generated length (the tiny model's
  // 48-frame limit is above the clips' 40).
  ClipSampler s = o.clips;
  s.max_frames = g.max_frames();
  std::mt19937_64 rng(o.seed);
  double skate = 0;
  for (const auto& c : s.draw(d, rng))
    skate += eval::foot_skating_ratio(features::joints_from_tensor(d.clips[size_t(c.clip)].joints.narrow(0, 0, c.frames)));
  EXPECT_NEAR(a.foot_skate_gt, skate / 5, 1e-12);
  o.clips.split = "val";
  o.clips.count = 1;
  EXPECT_THROW(evaluate_generation_quality(g, d, o), Error);  // fewer than two clips: no FID
}

TEST(TextMotion, GroundTruthAgainstItselfHasZeroFid) {
  model::MotionData d = tiny_dataset(8);
  model::Generator g = test::tiny_generator();
  model::LoadedEvaluator ev = test::tiny_evaluator();
  TextMotionOptions o;
  o.repeats = 2;
  o.batch = 4;
  o.gen_batch = 3;
  o.diversity_pairs = 4;
  o.progress = false;
  auto r = evaluate_text_motion(ev, &g, d, o);
  EXPECT_EQ(r.samples_per_repeat, 8);  // 9 test clips of >= 24 rows (the mirror counts) -> 2 whole batches
  EXPECT_TRUE(r.has_generated);
  EXPECT_NEAR(r.ground_truth.fid.mean, 0.0, 1e-6);
  for (double v : {r.ground_truth.top1.mean, r.ground_truth.top3.mean, r.generated.top3.mean}) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_GE(r.ground_truth.top3.mean, r.ground_truth.top1.mean);
  EXPECT_GT(r.generated.fid.mean, 0.0);
  auto gt_only = evaluate_text_motion(ev, nullptr, d, o);
  EXPECT_FALSE(gt_only.has_generated);
  EXPECT_EQ(gt_only.to_markdown("c", "m").find("generated |"), std::string::npos);
}

TEST(JointControl, ControlBringsThePelvisCloserThanTheUncontrolledMotion) {
  model::MotionData d = tiny_dataset(3);
  model::Generator g = test::tiny_generator();
  JointControlOptions o;
  o.clips.count = 2;
  o.densities = {"2", "100%"};
  o.schedule.final_iterations = 200;
  o.schedule.retry_iterations_per_step = 0;  // FailingRowsAreRetriedWithLogitsStepsAsGenerateDoes
  o.progress = false;
  auto r = evaluate_joint_control(g, d, o);
  ASSERT_EQ(r.rows.size(), 2u);
  for (const auto& row : r.rows) {
    EXPECT_EQ(row.motions, 2);
    EXPECT_LT(row.controlled.avg, row.uncontrolled.avg) << row.density;
    EXPECT_GE(row.met_fraction, 0.0);
    EXPECT_LE(row.met_fraction, 1.0);
    EXPECT_GT(row.decoder_passes, 0);
    // Bodies (issue 17): a random model's raw bones wobble and its outputs are fitted, on both sides.
    EXPECT_GT(row.bone_change_raw, 0.01) << row.density;
    EXPECT_GT(row.bone_change_raw_uncontrolled, 0.01);
    EXPECT_GT(row.fit_residual_max, 0.0);
    EXPECT_GT(row.fit_residual_max_uncontrolled, 0.0);
    // Each motion's worst entry is at least its mean, and the verdict is the tolerance's on it.
    ASSERT_EQ(row.per_motion.size(), 2u) << row.density;
    for (const auto& m : row.per_motion) {
      EXPECT_GE(m.worst_err, m.avg_err - 1e-12);
      if (std::abs(m.worst_err - o.tolerance) > 1e-5) EXPECT_EQ(m.within_tolerance, m.worst_err <= o.tolerance) << m.clip;
      EXPECT_FALSE(m.worst_joint.empty());
      EXPECT_EQ(m.worst_joint, "pelvis");  // the only joint controlled
    }
  }
  EXPECT_NEAR(r.mean.controlled.avg, (r.rows[0].controlled.avg + r.rows[1].controlled.avg) / 2, 1e-12);
  EXPECT_NEAR(r.mean.fit_residual_max, (r.rows[0].fit_residual_max + r.rows[1].fit_residual_max) / 2, 1e-12);
  EXPECT_EQ(r.mean.fit_residual_max_uncontrolled, r.rows[0].fit_residual_max_uncontrolled);
  EXPECT_NE(r.to_markdown("c", "m").find("| 100% | 2 |"), std::string::npos);
}

// Rows whose targets fail are generated again with logits steps, as `generate` retries them
// (control/retry_failing.hpp): with a tolerance no row meets, every clip's passes grow by at least
// the retry's logits iterations (10 unmasking steps x retry_iterations_per_step) and its own final stage.
TEST(JointControl, FailingRowsAreRetriedWithLogitsStepsAsGenerateDoes) {
  model::MotionData d = tiny_dataset(3);
  model::Generator g = test::tiny_generator();
  JointControlOptions o;
  o.clips.count = 2;
  o.densities = {"100%"};
  o.tolerance = 0;  // within floating-point precision: no row of a tiny model meets it
  o.schedule.final_iterations = 10;
  o.schedule.fit_rounds = 0;
  o.schedule.skating_round_iterations = 0;
  o.schedule.refinement.iterations = 0;
  o.progress = false;
  o.schedule.retry_iterations_per_step = 0;
  const auto once = evaluate_joint_control(g, d, o);
  o.schedule.retry_iterations_per_step = 3;
  o.schedule.retry_final_iterations = 25;  // the retry's own final stage, 25 embedding iterations after its logits steps
  const auto retried = evaluate_joint_control(g, d, o);
  ASSERT_EQ(once.rows.size(), 1u);
  EXPECT_EQ(once.rows[0].met_fraction, 0.0);
  EXPECT_GE(retried.rows[0].decoder_passes, once.rows[0].decoder_passes + 10 * 3 + 25);
}

// Clips on two workers score what they score on one: the targets are drawn first, in clip order.
TEST(JointControl, TwoWorkersReportWhatOneDoes) {
  model::MotionData d = tiny_dataset(3);
  model::Generator g = test::tiny_generator();
  JointControlOptions o;
  o.clips.count = 3;
  o.joints = "cross";  // draws its joints from the generator too
  o.densities = {"2", "25%"};
  o.schedule.final_iterations = 10;
  o.schedule.fit_round_iterations = 5;
  o.schedule.skating_round_iterations = 5;
  o.schedule.retry_iterations_per_step = 0;
  o.schedule.refinement.iterations = 20;
  o.progress = false;
  o.workers = 1;
  const auto one = evaluate_joint_control(g, d, o);
  o.workers = 2;
  const auto two = evaluate_joint_control(g, d, o);
  EXPECT_EQ(two.workers, 2);
  auto strip = [](nlohmann::json j) {
    j.erase("workers"), j.erase("wall_seconds_per_motion");
    for (auto& r : j["densities"]) r.erase("seconds_per_motion");
    j["mean"].erase("seconds_per_motion");
    return j;
  };
  EXPECT_EQ(strip(one.to_json()), strip(two.to_json()));
}

// The paper's ablation: each arm runs what its name says, on the same clips and targets.
TEST(ControlAblation, EachArmRunsWhatItsNameSaysOnTheSameClips) {
  model::MotionData d = tiny_dataset(3);
  model::Generator g = test::tiny_generator();
  model::LoadedEvaluator ev = test::tiny_evaluator();
  JointControlOptions o;
  o.clips.count = 2;
  o.densities = {"2", "25%"};
  o.schedule.final_iterations = 30;
  o.schedule.fit_rounds = 0;
  o.schedule.refinement.iterations = 0;
  o.progress = false;
  o.quality.evaluator = &ev;
  o.quality.ground_truth = ground_truth_embeddings(ev, d, "test");
  EXPECT_THROW(evaluate_control_ablation(g, d, o), Error);  // no regularizer in the model
  g.regularizer.model = test::tiny_regularizer(g);
  ControlAblation a = evaluate_control_ablation(g, d, o);
  ASSERT_EQ(a.arms.size(), 3u);
  const JointControl &no_reg = a.arms[0].result, &no_opt = a.arms[1].result, &full = a.arms[2].result;
  EXPECT_EQ(a.arms[0].name, "without the regularizer");
  EXPECT_FALSE(no_reg.regularized);
  EXPECT_TRUE(no_opt.regularized);
  EXPECT_TRUE(full.regularized);
  EXPECT_EQ(no_opt.mean.decoder_passes, 0);
  EXPECT_GT(full.mean.decoder_passes, 0);
  // A zero-initialised regularizer adds nothing: full is the optimisation alone, to the bit.
  EXPECT_EQ(full.mean.controlled.avg, no_reg.mean.controlled.avg);
  // The optimisation is what brings the targets close.
  EXPECT_LT(full.mean.controlled.avg, no_opt.mean.controlled.avg);
  // The same clips and targets: the uncontrolled errors agree across arms.
  EXPECT_EQ(no_opt.mean.uncontrolled.avg, full.mean.uncontrolled.avg);
  for (const auto* r : {&no_reg, &no_opt, &full}) {
    EXPECT_EQ(r->quality.motions, 2);  // per density: as many as the uncontrolled motions
    EXPECT_EQ(r->quality_uncontrolled.motions, 2);
    EXPECT_GE(r->quality.fid, 0);
    EXPECT_GE(r->quality.r_precision_top3, 0);
    EXPECT_LE(r->quality.r_precision_top3, 1);
    EXPECT_GT(r->quality.mm_dist, 0);
  }
  const std::string md = a.to_markdown("c", "m");
  for (const char* row : {"| no control |", "| without the regularizer |", "| without the optimisation |", "| full |"})
    EXPECT_NE(md.find(row), std::string::npos) << row;
  EXPECT_EQ(a.to_json()["arms"].size(), 3u);
}

// Motions that are the ground truth itself score FID 0 against it.
TEST(LearntQuality, TheGroundTruthScoresZeroFidAgainstItself) {
  model::MotionData d = tiny_dataset(4);
  model::LoadedEvaluator ev = test::tiny_evaluator();
  std::vector<JointPositions> truth;
  std::vector<std::string> prompts;
  for (const auto& c : d.clips)
    if (c.split == data::Split::kTest && c.joints.size(0) >= 24 && c.name.find('#') == std::string::npos)
      truth.push_back(features::joints_from_tensor(c.joints)), prompts.push_back(c.captions[0]);
  LearntQuality q{&ev, ev.embed_motions(truth)};
  LearntScores s = score_motions(q, truth, prompts);
  EXPECT_EQ(s.motions, int(truth.size()));
  EXPECT_NEAR(s.fid, 0.0, 1e-6);
  EXPECT_NEAR(s.mm_dist, eval::matching_distance(ev.embed_captions(prompts), q.ground_truth), 1e-12);
  EXPECT_EQ(score_motions(LearntQuality{}, truth, prompts).fid, -1);  // no evaluator: not measured
}

// Which evaluator a benchmark scores with: a named one must load; the model folder's is optional.
TEST(LearntQuality, FindEvaluatorTakesTheNamedOneOrTheFoldersOrNone) {
  const auto dir = test::temp_dir("find_evaluator");
  EXPECT_FALSE(find_evaluator(dir, "", false).has_value());  // the folder has none: not measured
  EXPECT_FALSE(find_evaluator(dir, dir / "missing.ckpt", true).has_value());  // --no-quality wins
  try {
    find_evaluator(dir, dir / "missing.ckpt", false);
    ADD_FAILURE() << "a named evaluator that does not exist must be an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.ckpt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace maskctl::evaluation

// The length head's readings against a hand computation. Lengths 0..10 tokens; generation draws
// among 6..10 (model::kMinPredictedTokens), so the huge logits below 6 must not count. Over 6..10
// the probabilities are 0.35, 0.2, ~0, 0.05, 0.4: the mode is 10 tokens (40 frames), the median
// 7 (cumulative 0.35, 0.55: 28 frames), the mean 6 + (0.2 + 0.15 + 1.6) = 7.95 -> 8 (32 frames).
TEST(LengthPrediction, ModeMedianAndMeanOfTheHeadByHand) {
  std::vector<double> p{0.35, 0.2, 1e-12, 0.05, 0.4};
  torch::Tensor row = torch::full({11}, 100.0, torch::kFloat);
  for (int k = 0; k < 5; ++k) row[6 + k] = float(std::log(p[size_t(k)]));
  EXPECT_EQ(evaluation::predicted_frames(row, evaluation::LengthReading::kMode), 40);
  EXPECT_EQ(evaluation::predicted_frames(row, evaluation::LengthReading::kMedian), 28);
  EXPECT_EQ(evaluation::predicted_frames(row, evaluation::LengthReading::kMean), 32);
  EXPECT_THROW(evaluation::predicted_frames(row, evaluation::LengthReading::kTrainMedian), Error);
  EXPECT_THROW(evaluation::predicted_frames(torch::zeros({5}), evaluation::LengthReading::kMode), Error);
}
