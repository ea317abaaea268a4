#pragma once
// Joint control on held-out clips (`maskctl eval control`), the OmniControl protocol as
// MaskControl uses it (METHOD.md 6.1). For each sampled test clip and each density, targets are
// the clip's own global joints at frames drawn uniformly without replacement inside its length
// (at most model::kMaxFrames); one of its captions is the prompt. Reports Avg. err, Loc. err, Traj. err
// (0.5 m, and 0.2 m), foot skating and seconds per motion for the controlled motions, and the same
// errors for motions generated from the same prompt and seed without control (the baseline that
// says how much the control did).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "maskctl/control/controlled_generator.hpp"
#include "maskctl/eval/control_metrics.hpp"
#include "maskctl/evaluation/clip_sampler.hpp"
#include "maskctl/evaluation/learnt_quality.hpp"
#include "maskctl/model/generator.hpp"

namespace maskctl::evaluation {

struct JointControlOptions {
  ClipSampler clips{.count = 32, .whole_tokens = false};  // count 0 = all of the split
  // pelvis, left_foot, right_foot, head, left_wrist, right_wrist, or cross (a random non-empty
  // subset of those six per motion).
  std::string joints = "pelvis";
  // "N" keyframes or "P%" of the frames (at least one).
  std::vector<std::string> densities = {"1", "2", "5", "25%", "100%"};
  control::ControlSchedule schedule = control::ControlSchedule::fast();
  double tolerance = 0.01;      // early stop once every target is this close (metres)
  uint64_t seed = 1;
  double cfg = model::kCfgUnderGoals;
  // Also optimise the physical goals (goals/goal_spec.hpp QuickGoals::physical: feet that do not
  // skate, no self-collision); needs the geometry build.
  bool physical = false;
  // FID, R-precision and MM-Dist of the controlled motions (each density's alone, then the mean
  // over densities) and of the uncontrolled ones; no evaluator: not measured.
  LearntQuality quality;
  bool progress = true;
  // Clips generated at once, one intra-op thread each (0: one per core); the figures do not
  // depend on it, the seconds per motion do (each clip's own time, beside the others).
  int workers = 1;
  std::string Validate() const;
};

struct JointControl {
  struct Row {
    std::string density;
    int motions = 0;
    eval::ControlErrors controlled, uncontrolled;
    double avg_err_half_width = 0;  // 95% interval of the controlled Avg. err over motions
    double met_fraction = 0;        // motions whose every target ended within the tolerance
    double foot_skate = 0, foot_skate_uncontrolled = 0, foot_skate_ground_truth = 0;  // the clips' own, the natural level
    // Deepest self-penetration per motion (skeleton/self_collision.hpp), m: mean and max over motions.
    double self_penetration = 0, self_penetration_max = 0, self_penetration_uncontrolled = 0, self_penetration_ground_truth = 0;
    // Bodies (issue 17): the skeleton fit's largest residual per motion and the network's raw joints'
    // largest bone-length change (eval::max_bone_length_change), mean over motions.
    double fit_residual_max = 0, fit_residual_max_uncontrolled = 0, bone_change_raw = 0, bone_change_raw_uncontrolled = 0;
    double seconds_per_motion = 0, decoder_passes = 0;
    // One per motion (JSON only): where its largest target error is, so a miss can be traced to
    // a clip, a joint and a frame.
    struct Motion {
      std::string clip;
      uint64_t seed = 0;
      bool within_tolerance = false;
      double avg_err = 0, worst_err = 0;  // m
      std::string worst_joint;
      int worst_frame = 0, targets = 0;
    };
    std::vector<Motion> per_motion;
  };
  JointControlOptions options;
  std::vector<Row> rows;  // one per density
  Row mean;               // the mean over densities (what the tables report)
  bool regularized = false;  // the Logits Regularizer steered the unmasking
  // The run's wall time over its motions (every density's), on `workers` clips at once: what a
  // batch of motions costs on the cores, beside the rows' per-motion seconds.
  double wall_seconds_per_motion = 0;
  int workers = 1;
  LearntScores quality, quality_uncontrolled;  // JointControlOptions::quality
  nlohmann::json to_json() const;
  std::string to_markdown(const std::string& command, const std::string& machine) const;
};

JointControl evaluate_joint_control(model::Generator& generator, const model::MotionData& data, const JointControlOptions& options);

// MaskControl's ablation (METHOD.md 5.4) on this project's model and data, in one run over the
// same clips, prompts, targets and seeds: no control (the uncontrolled motions), without the
// Logits Regularizer (logits optimisation alone), without the optimisation (the regularizer
// alone: no logits or embedding iterations), and both (the given schedule). The paper's direction:
// the regularizer keeps quality, the optimisation gives precision.
struct ControlAblation {
  struct Arm {
    std::string name;
    JointControl result;
  };
  std::vector<Arm> arms;  // without the regularizer, without the optimisation, full
  nlohmann::json to_json() const;
  std::string to_markdown(const std::string& command, const std::string& machine) const;
};
// Needs a generator with a regularizer (the model folder's control.ckpt).
ControlAblation evaluate_control_ablation(model::Generator& generator, const model::MotionData& data, const JointControlOptions& options);

struct EvalControlJob {
  std::filesystem::path model;  // folder with tokenizer.ckpt, t2m.ckpt, residual.ckpt (control.ckpt)
  std::filesystem::path data;   // built dataset folder
  // The text-motion evaluator for FID, R-precision and MM-Dist; empty: the model folder's
  // evaluator.ckpt where it has one. `no_quality` skips them.
  std::filesystem::path evaluator;
  bool no_quality = false;
  JointControlOptions options;
  std::string Validate() const { return options.Validate(); }
  JointControl Run() const;
  ControlAblation RunAblation() const;
};

}  // namespace maskctl::evaluation
