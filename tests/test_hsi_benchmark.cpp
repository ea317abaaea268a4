#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "maskctl/core/error.hpp"
#include "maskctl/evaluation/hsi_benchmark.hpp"
#include "maskctl/render/canvas.hpp"
#include "maskctl/render/motion_picture.hpp"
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
    EXPECT_LE(t.decoder_passes, 5.0 + 5.0 * o.schedule.fit_rounds) << t.name;  // the schedule's cap
    EXPECT_GT(t.seconds_per_sample, 0) << t.name;
    // The per-sample rows add up to the task's rates and means.
    ASSERT_EQ(t.per_sample.size(), 2u) << t.name;
    int failed = 0;
    double error = 0;
    for (const auto& s : t.per_sample) failed += s.goal_failed || s.implausible, error += s.error;
    EXPECT_DOUBLE_EQ(t.failure_rate, failed / 2.0) << t.name;
    EXPECT_NEAR(t.constraint_error, error / 2, 1e-12) << t.name;
    EXPECT_EQ(t.per_sample[1].seed, t.per_sample[0].seed + 1) << t.name;
  }
  EXPECT_EQ(r.to_json()["tasks"].size(), 3u);
  EXPECT_NE(r.to_markdown("cmd", "machine").find("| HSI-3 limited space | 2 |"), std::string::npos);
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
  std::filesystem::remove_all(dir);
  o.picture_prefix.clear();
  o.tasks = {"hsi4"};
  EXPECT_THROW(evaluation::run_hsi_benchmark(gen, prompts, {}, o), Error);
}
