#pragma once
// `maskctl eval hsi`: the human-scene-interaction tasks of ProgMoGen (METHOD.md 6.4) and one task
// per shipped scene spec, run through the same pipeline as `maskctl generate --goals`
// (control/goal_generation.hpp), over in-memory inputs: a generator, the prompts, HSI-1's
// ground-truth head heights. Per task: the protocol's constraint error, failure rate (a sample
// fails when a goal fails or its body is implausible), deepest penetration, plausibility beside
// the unconstrained motion of the same prompt and seed, seconds and decoder passes per sample.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "maskctl/control/body_prior.hpp"
#include "maskctl/control/controlled_generator.hpp"
#include "maskctl/control/objectives_for.hpp"
#include "maskctl/evaluation/clip_sampler.hpp"
#include "maskctl/evaluation/learnt_quality.hpp"
#include "maskctl/goals/physical_limits.hpp"
#include "maskctl/goals/route_planner.hpp"
#include "maskctl/model/evaluator.hpp"
#include "maskctl/model/generator.hpp"

namespace maskctl::evaluation {

struct HsiPrompt {
  std::string text;
  int frames = 120;
};

// HSI-1: a held-out clip's caption, length and head heights (joint 15, y) at frames 0, L/2, L-1.
struct HeadTargets {
  HsiPrompt prompt;
  std::array<double, 3> heights{};
};

struct HsiOptions {
  control::ControlSchedule schedule = control::ControlSchedule::fast();
  control::BodyPriorOptions body;
  double route_weight = control::ObjectiveRequest{}.route_weight;
  double loop_weight = control::ObjectiveRequest{}.loop_weight;
  goals::RouteOptions route;  // how scene routes are planned and timed
  int samples = 32;                       // per task (prompts cycle, each sample its own seed)
  uint64_t seed = 1;
  // Sample i draws seed + seed_offset + i. A scene task's prompt and length come from its spec,
  // so without an offset the val and test runs of it would be the same motions:
  // split_seed_offset gives each split its own seeds (test keeps 0).
  uint64_t seed_offset = 0;
  double cfg = model::kCfgUnderGoals;
  // Every skeleton fit locks planted feet (skeleton/foot_lock.hpp) on both sides. Off by default,
  // as in controlled `generate`: on the val split it raised the low ceiling's failures from 0 to
  // 50% of 8 (the lock's edit grows the fit residual of skating controlled feet past the rule).
  // The controlled side still tries it last where its goals hold (schedule.lock_feet_where_goals_hold).
  bool foot_lock = false;
  // An implausible sample: acceleration above this (the data's 99.9th percentile, m/frame^2), or a
  // skeleton-fit residual (outputs are fitted to a fixed skeleton, skeleton/skeleton_fit.hpp) more
  // than `fit_slack` metres above the unconstrained motion's of the same prompt and seed: the
  // network bent its bones to reach the goal and the fixed skeleton could not follow. Without a
  // fit (GenerateOptions::fit_skeleton false), a bone-length change more than `bone_slack` above.
  // Or the pelvis rising or sinking faster than `pelvis_vertical_speed_limit` (the data's 99.9th
  // percentile, m/frame): a half-metre squat-and-rise within a few frames, which the acceleration
  // rule lets through when it is spread over 8 frames (HSI-2, bench/results/hsi2.md).
  double acceleration_limit = control::kDataAcceleration999;
  double pelvis_vertical_speed_limit = goals::physical::kDataPelvisVerticalSpeedPerFrame999;
  double fit_slack = control::kFitResidualSlack;
  double bone_slack = 0.01;
  std::vector<std::filesystem::path> scene_specs;  // one task each (objectives/*.yaml): "scene NAME" with a scene, "goals NAME" without
  std::vector<std::string> tasks;                   // subset of hsi1, hsi2, hsi2_literal, hsi3, scenes; empty = all
  // When set, the first sample of each task is drawn there (render/motion_picture.hpp) as
  // PREFIX_<task>.png: its goals, scene, planned route and violations; and its poses beside the
  // unconstrained motion's (render/pose_strip.hpp) as PREFIX_<task>_poses.png.
  std::string picture_prefix;
  // Motion quality beside the goals (issue 15: controlled FID against the unconstrained model's):
  // every controlled and unconstrained motion and its prompt through the learnt evaluator.
  LearntQuality quality;
  bool progress = true;
  // Samples generated at once, one intra-op thread each (0: one per core). The figures do not
  // depend on it; the seconds do (HsiTaskResult::wall_seconds_per_sample).
  int workers = 1;
  std::string Validate() const;
};

struct HsiTaskResult {
  std::string name, protocol;
  int samples = 0;
  double constraint_error = 0;      // m, the protocol's definition, mean over samples
  double failure_rate = 0;          // goal failed or implausible
  double goal_failure_rate = 0;     // goal failed
  double implausible_rate = 0, implausible_rate_unconstrained = 0;  // the same rule on the plain motions
  double deepest_penetration_cm = 0;  // scene tasks: largest obstacle / ceiling violation
  double bone_change = 0, bone_change_unconstrained = 0;  // max over samples of max relative change
  double fit_residual_max = 0, fit_residual_max_unconstrained = 0;    // m, max over samples
  double fit_residual_mean = 0, fit_residual_mean_unconstrained = 0;  // m, mean over samples of the fit's mean
  double max_acceleration = 0, max_acceleration_unconstrained = 0;  // m/frame^2
  double pelvis_vertical_speed = 0, pelvis_vertical_speed_unconstrained = 0;  // m/frame, max over samples
  double foot_skate = 0, foot_skate_unconstrained = 0;
  double self_penetration_cm = 0, self_penetration_unconstrained_cm = 0;  // deepest over samples (skeleton/self_collision.hpp)
  // seconds_per_sample: one sample's own time, from its start to its end (with several workers, beside
  // the others); wall_seconds_per_sample: the task's wall time over its samples, what a batch of
  // samples costs on `workers` of the cores.
  double seconds_per_sample = 0, wall_seconds_per_sample = 0, decoder_passes = 0;
  int workers = 1;
  double routes_planned = 0;        // fraction of samples with a route
  // LearntQuality; -1 where not measured. FID of this task's samples alone: few samples, read it as
  // a rough figure (HsiResult's pooled one is steadier).
  double mm_dist = -1, mm_dist_unconstrained = -1, fid = -1, fid_unconstrained = -1;
  std::string picture;              // the first sample's picture, when one was asked for
  std::string poses_picture;        // and its pose strip
  std::vector<std::string> notes;
  // One row per sample (JSON only): seed, prompt, what failed and the figures the verdict used.
  struct Sample {
    uint64_t seed = 0;
    std::string prompt;
    bool goal_failed = false, implausible = false;
    double error = 0, fit_residual_max = 0, fit_residual_max_unconstrained = 0, max_acceleration = 0;
    double foot_skate = 0, foot_skate_unconstrained = 0, seconds = 0, decoder_passes = 0;
    double fit_residual_mean = 0, fit_residual_mean_unconstrained = 0;
    int skeleton_fits = 0;    // of the controlled generation's final stage (ControlReport)
    double seconds_fit = 0;   // what those fits took of `seconds`
    std::string fit_worst, fit_worst_unconstrained;  // where the fit's residual peaks: "joint@frame"
    std::string why;  // empty when it passed: the goals that failed, then the plausibility rule broken
    double pelvis_vertical_speed = 0;  // m/frame (eval::max_vertical_speed of the pelvis)
  };
  std::vector<Sample> per_sample;
  nlohmann::json to_json() const;
};

struct HsiResult {
  std::vector<HsiTaskResult> tasks;
  // Every task's samples together against the ground truth (LearntQuality); -1 where not measured.
  int pooled_samples = 0;
  double fid = -1, fid_unconstrained = -1, mm_dist = -1, mm_dist_unconstrained = -1;
  nlohmann::json to_json() const;
  std::string to_markdown(const std::string& command, const std::string& machine) const;
};

// `prompts`: walking and running prompts for HSI-2/3; `head`: HSI-1 targets (empty: HSI-1 is
// skipped with a note).
HsiResult run_hsi_benchmark(model::Generator& generator, const std::vector<HsiPrompt>& prompts, const std::vector<HeadTargets>& head,
                            const HsiOptions& opt);

// The benchmark's inputs from a dataset's split: every original clip of at least 51 rows in an
// order shuffled by `seed`, with its first caption: HSI-1 targets from all of them, HSI-2/3
// prompts from those whose caption walks, runs or jogs (at least 52 frames, the protocol's).
struct HsiInputs {
  std::vector<HsiPrompt> prompts;
  std::vector<HeadTargets> head;
};
// 0 for test, 100000 for val, 200000 for train: seeds that never meet between splits.
uint64_t split_seed_offset(const std::string& split);

HsiInputs hsi_inputs_from_data(const model::MotionData& data, const std::string& split, uint64_t seed);

}  // namespace maskctl::evaluation
