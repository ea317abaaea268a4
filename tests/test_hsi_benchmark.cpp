#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "maskctl/core/error.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/evaluation/hsi_benchmark.hpp"
#include "maskctl/render/canvas.hpp"
#include "maskctl/render/motion_picture.hpp"
#include "maskctl/render/pose_strip.hpp"
#include "tiny_model.hpp"

using namespace maskctl;

// The protocol end to end on a tiny random model: every task reports in its own terms, and a
// missing input is said, not invented.
TEST(HsiBenchmark, RunsEveryTaskOnATinyModel) {
  auto gen = test::tiny_generator();
  evaluation::HsiOptions o;
  o.samples = 2;
  o.schedule.final_iterations = 5;
  o.schedule.fit_round_iterations = 5;  // after the skeleton fit, up to fit_rounds more rounds
  o.schedule.skating_round_iterations = 5;  // and a skating round where the goals hold
  o.schedule.retry_iterations_per_step = 0;  // the passes are capped below; the retry is tested in test_control
  o.progress = false;
  o.tasks = {"hsi1", "hsi2", "hsi3"};
  std::vector<evaluation::HsiPrompt> prompts{{"a person walks forward", 40}};
  auto none = evaluation::run_hsi_benchmark(gen, prompts, {}, o);
  ASSERT_EQ(none.tasks.size(), 3u);
  EXPECT_EQ(none.tasks[0].samples, 0);  // HSI-1 without held-out clips: skipped, with a note
  ASSERT_FALSE(none.tasks[0].notes.empty());
  EXPECT_NE(none.tasks[0].notes[0].find("skipped"), std::string::npos);
  evaluation::HeadTargets h{{"a person runs", 40}, {1.0, 0.9, 1.0}};
  auto r = evaluation::run_hsi_benchmark(gen, prompts, {h}, o);
  ASSERT_EQ(r.tasks.size(), 3u);
  for (const auto& t : r.tasks) {
    EXPECT_EQ(t.samples, 2) << t.name;
    EXPECT_GE(t.constraint_error, 0) << t.name;
    EXPECT_GE(t.failure_rate, t.goal_failure_rate) << t.name;  // implausible samples fail too
    EXPECT_GE(t.failure_rate, t.implausible_rate) << t.name;
    EXPECT_LE(t.failure_rate, 1.0) << t.name;
    EXPECT_LE(t.decoder_passes, 5.0 + 5.0 * o.schedule.fit_rounds + 5.0) << t.name;  // the schedule's cap
    EXPECT_GT(t.seconds_per_sample, 0) << t.name;
    // The per-sample rows add up to the task's rates and means.
    ASSERT_EQ(t.per_sample.size(), 2u) << t.name;
    int failed = 0;
    double error = 0;
    for (const auto& s : t.per_sample) {
      failed += s.goal_failed || s.implausible, error += s.error;
      // Every failure says why, and a pass says nothing.
      EXPECT_EQ(s.why.empty(), !(s.goal_failed || s.implausible)) << t.name << ": " << s.why;
      // The fits are counted (at least the output's) and their time is part of the sample's.
      EXPECT_GE(s.skeleton_fits, 1) << t.name;
      EXPECT_GT(s.seconds_fit, 0) << t.name;
      EXPECT_LT(s.seconds_fit, s.seconds) << t.name;
    }
    EXPECT_DOUBLE_EQ(t.failure_rate, failed / 2.0) << t.name;
    EXPECT_NEAR(t.constraint_error, error / 2, 1e-12) << t.name;
    EXPECT_EQ(t.per_sample[1].seed, t.per_sample[0].seed + 1) << t.name;
  }
  EXPECT_EQ(r.tasks[2].per_sample[0].seed, o.seed);
  EXPECT_DOUBLE_EQ(r.tasks[2].routes_planned, 1.0);  // HSI-3's square, no scene: a loop in it (goals/region_loop.hpp)
  EXPECT_DOUBLE_EQ(r.tasks[1].routes_planned, 0.0);  // HSI-2 has no region
  EXPECT_EQ(r.to_json()["tasks"].size(), 3u);
  EXPECT_NE(r.to_markdown("cmd", "machine").find("| HSI-3 limited space | 2 |"), std::string::npos);
  // The val split draws other seeds than test's, so a scene task's val motions are not its test ones.
  EXPECT_EQ(evaluation::split_seed_offset("test"), 0u);
  EXPECT_GE(evaluation::split_seed_offset("val"), 1000u);
  EXPECT_NE(evaluation::split_seed_offset("val"), evaluation::split_seed_offset("train"));
  EXPECT_THROW(evaluation::split_seed_offset("validation"), Error);
  evaluation::HsiOptions shifted = o;
  shifted.tasks = {"hsi3"};
  shifted.samples = 1;
  shifted.seed_offset = evaluation::split_seed_offset("val");
  EXPECT_EQ(evaluation::run_hsi_benchmark(gen, prompts, {}, shifted).tasks[0].per_sample[0].seed, o.seed + shifted.seed_offset);
  EXPECT_THROW(evaluation::run_hsi_benchmark(gen, {}, {}, o), Error);
  // Pictures: the first sample of each task, decoded back: a PNG of the picture's size.
  auto dir = std::filesystem::temp_directory_path() / ("maskctl_hsi_pictures_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  o.tasks = {"hsi3"};
  o.samples = 1;
  o.picture_prefix = (dir / "hsi").string();
  auto p = evaluation::run_hsi_benchmark(gen, prompts, {}, o);
  ASSERT_EQ(p.tasks.size(), 1u);
  EXPECT_EQ(p.tasks[0].picture, (dir / "hsi_hsi_3_limited_space.png").string());
  auto png = render::read_png(p.tasks[0].picture);
  EXPECT_EQ(png.width, render::MotionPicture{}.width);
  EXPECT_NE(p.to_markdown("c", "m").find("](hsi_hsi_3_limited_space.png)"), std::string::npos);
  EXPECT_EQ(p.tasks[0].poses_picture, (dir / "hsi_hsi_3_limited_space_poses.png").string());
  EXPECT_EQ(render::read_png(p.tasks[0].poses_picture).width, render::PoseStrip{}.width);
  EXPECT_NE(p.to_markdown("c", "m").find("](hsi_hsi_3_limited_space_poses.png)"), std::string::npos);
  std::filesystem::remove_all(dir);
  o.picture_prefix.clear();
  o.tasks = {"hsi4"};
  EXPECT_THROW(evaluation::run_hsi_benchmark(gen, prompts, {}, o), Error);
}

// `samples` per task, every stage of the schedule `iterations` long, no logits retry, no progress.
static evaluation::HsiOptions few_short_samples(int samples, int iterations) {
  evaluation::HsiOptions o;
  o.samples = samples;
  o.schedule.final_iterations = iterations;
  o.schedule.fit_round_iterations = iterations;
  o.schedule.skating_round_iterations = iterations;
  o.schedule.retry_iterations_per_step = 0;
  o.progress = false;
  return o;
}

// The pelvis rule judges both sides by the same figure: with a bound below every motion's
// vertical speed, every sample and its unconstrained motion are implausible and say why; with one
// above, the rule rejects nothing, and the speed it read is the same either way.
TEST(HsiBenchmark, ThePelvisVerticalSpeedRuleRejectsBothSidesAlike) {
  auto gen = test::tiny_generator();
  evaluation::HsiOptions o = few_short_samples(2, 3);
  o.tasks = {"hsi3"};
  o.acceleration_limit = 1e9;  // only the pelvis rule and the fit's can reject
  std::vector<evaluation::HsiPrompt> prompts{{"a person walks forward", 40}};
  o.pelvis_vertical_speed_limit = 1e-9;
  const auto strict = evaluation::run_hsi_benchmark(gen, prompts, {}, o).tasks.at(0);
  o.pelvis_vertical_speed_limit = 1e9;
  const auto loose = evaluation::run_hsi_benchmark(gen, prompts, {}, o).tasks.at(0);
  EXPECT_DOUBLE_EQ(strict.implausible_rate, 1.0);
  EXPECT_DOUBLE_EQ(strict.implausible_rate_unconstrained, 1.0);
  EXPECT_DOUBLE_EQ(strict.failure_rate, 1.0);
  EXPECT_DOUBLE_EQ(loose.implausible_rate_unconstrained, 0.0);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_NE(strict.per_sample[i].why.find("pelvis vertical speed"), std::string::npos) << strict.per_sample[i].why;
    EXPECT_EQ(loose.per_sample[i].why.find("pelvis vertical speed"), std::string::npos) << loose.per_sample[i].why;
    EXPECT_GT(strict.per_sample[i].pelvis_vertical_speed, 0);
    EXPECT_DOUBLE_EQ(strict.per_sample[i].pelvis_vertical_speed, loose.per_sample[i].pelvis_vertical_speed);
  }
  EXPECT_GT(strict.pelvis_vertical_speed_unconstrained, 0);
  o.pelvis_vertical_speed_limit = 0;
  EXPECT_THROW(evaluation::run_hsi_benchmark(gen, prompts, {}, o), Error);
}

// Samples on two workers are the samples of one: each has its own seed and generator, and the
// report accumulates them in sample order.
TEST(HsiBenchmark, TwoWorkersReportWhatOneDoes) {
  auto gen = test::tiny_generator();
  evaluation::HsiOptions o = few_short_samples(3, 5);
  o.tasks = {"hsi2", "hsi3"};
  std::vector<evaluation::HsiPrompt> prompts{{"a person walks forward", 40}, {"a person runs", 44}};
  o.workers = 1;
  const auto one = evaluation::run_hsi_benchmark(gen, prompts, {}, o);
  o.workers = 2;
  const auto two = evaluation::run_hsi_benchmark(gen, prompts, {}, o);
  ASSERT_EQ(one.tasks.size(), two.tasks.size());
  for (size_t t = 0; t < one.tasks.size(); ++t) {
    auto a = one.tasks[t].to_json(), b = two.tasks[t].to_json();
    EXPECT_EQ(b["workers"], 2);
    for (auto* j : {&a, &b}) {
      for (const char* k : {"seconds_per_sample", "wall_seconds_per_sample", "workers"}) j->erase(k);
      for (auto& s : (*j)["per_sample"]) s.erase("seconds"), s.erase("seconds_fit");
    }
    EXPECT_EQ(a, b) << one.tasks[t].name;
  }
  o.workers = -1;
  EXPECT_THROW(evaluation::run_hsi_benchmark(gen, prompts, {}, o), Error);
}

// MM-Dist and FID of the unconstrained motions, by hand: the benchmark's unconstrained motion of
// sample i is plain generation with seed + i, so it can be made again here and scored directly.
TEST(HsiBenchmark, QualityOfTheUnconstrainedMotionsByHand) {
  auto gen = test::tiny_generator();
  model::LoadedEvaluator ev = test::tiny_evaluator();
  evaluation::HsiOptions o;
  o.samples = 3;
  o.schedule.final_iterations = 3;
  o.schedule.fit_round_iterations = 3;
  o.progress = false;
  o.tasks = {"hsi3"};
  std::vector<evaluation::HsiPrompt> prompts{{"a person walks forward", 40}, {"a person runs", 32}};
  std::vector<JointPositions> truth;
  for (int i = 0; i < 4; ++i) {
    model::GenerateOptions go;
    go.seed = 100 + uint64_t(i);
    truth.push_back(gen.generate({{"a person runs", 36}}, go)[0].joints);
  }
  o.quality.evaluator = &ev;
  o.quality.ground_truth = ev.embed_motions(truth);
  auto r = evaluation::run_hsi_benchmark(gen, prompts, {}, o);
  ASSERT_EQ(r.tasks.size(), 1u);
  std::vector<JointPositions> plain;
  std::vector<std::string> texts;
  for (int i = 0; i < 3; ++i) {
    model::GenerateOptions go;
    go.seed = o.seed + uint64_t(i);
    go.cfg = o.cfg;
    const auto& p = prompts[size_t(i) % prompts.size()];
    plain.push_back(gen.generate({{p.text, p.frames}}, go)[0].joints);
    texts.push_back(p.text);
  }
  auto m = ev.embed_motions(plain), t = ev.embed_captions(texts);
  double mm = 0;
  for (size_t i = 0; i < m.size(); ++i) {
    double d2 = 0;
    for (size_t k = 0; k < m[i].size(); ++k) d2 += (m[i][k] - t[i][k]) * (m[i][k] - t[i][k]);
    mm += std::sqrt(d2) / 3;
  }
  const auto& task = r.tasks[0];
  EXPECT_NEAR(task.mm_dist_unconstrained, mm, 1e-6 * mm);
  EXPECT_NEAR(task.fid_unconstrained, eval::frechet_distance(o.quality.ground_truth, m, eval::FeatureScaling::kNone), 1e-6);
  EXPECT_GE(task.fid, 0);
  EXPECT_GT(task.mm_dist, 0);
  // One task: the pooled figures are the task's.
  EXPECT_EQ(r.pooled_samples, 3);
  EXPECT_DOUBLE_EQ(r.fid, task.fid);
  EXPECT_NE(r.to_markdown("cmd", "machine").find("all tasks, 3 samples"), std::string::npos);
  EXPECT_NE(r.to_markdown("cmd", "machine").find("FID, all tasks"), std::string::npos);
}
