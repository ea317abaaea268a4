#pragma once
// MaskControl's Logits Optimization (METHOD.md 5): MaskGIT unmasking where, at every step, the
// step's logits of all positions are optimised through DES against the objectives before
// sampling, then a final stage optimises the code embeddings themselves and decodes them. The
// weights stay frozen; only logits and embeddings move. Batched: each sample's objectives see its
// own row, and the optimiser stops early once every objective of every sample is met.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "maskctl/control/joint_refinement.hpp"
#include "maskctl/control/objective.hpp"
#include "maskctl/model/generator.hpp"

namespace maskctl::control {

// What optimises the code embeddings in the final stage (METHOD.md 5.2).
enum class FinalSolver {
  kAdamW,  // the paper's: AdamW, betas (0.5, 0.9), final_lr with the cosine decay
  kLbfgs,  // Ceres' LBFGS with a Wolfe line search (control/lbfgs.hpp), final_iterations evaluations
};

// Which body priors the fit rounds weigh fit_round_body_scale x once the goals hold.
enum class FitRoundScaling {
  kEveryBodyPrior,      // every objective with `body` set
  kPlausibilityPriors,  // those with `repairs_body` (bones, rigidity, accelerations); the rest at 1x
};

// How the Logits Regularizer's steering meets classifier-free guidance.
enum class RegularizerGuidance {
  kInsidePasses,    // METHOD.md 4.2: both guidance passes run under the signal, only the text dropped
  kOutsideGuidance, // the base's guided logits plus the conditional pass's change under the signal
};

struct ControlSchedule {
  int iterations_per_step = 0;  // logits iterations at each unmasking step (reference 100)
  int final_iterations = 150;   // embedding iterations (reference 600)
  double lr = 6e-2;             // AdamW on the logits, betas (0.5, 0.9), weight decay 1e-6
  // AdamW on the embeddings (reference 6e-2). 0.4, chosen on the val split over 0.2: under scene
  // goals the main job's path passes in the embedding stage instead of needing the logits retry
  // (394 decoder passes a sample against 1,638), and controlled feet skate less on every task
  // (0.13-0.97x the unconstrained motion's, against 0.34-1.25x), with no failure in either
  // (bench/results/hsi_final_lr_val.md); cross joint control's error falls (0.54 -> 0.39 cm).
  double final_lr = 0.4;
  FinalSolver final_solver = FinalSolver::kAdamW;
  double tau = 1.0;             // Gumbel-softmax temperature
  // Each stage's learning rate follows a cosine from lr down to lr * lr_end_ratio over the
  // stage's iterations; 1 keeps it constant (the reference). 0.05 lowered the fast schedule's
  // pelvis error at the same cost (bench/results/control_schedules.md).
  double lr_end_ratio = 0.05;
  bool early_stop = true;       // stop a stage once every objective has converged (goals: within min(tolerance, 1 mm))
  // Goals see the decoded joints re-boned to their median bone lengths (control/rigid_bones.hpp),
  // so none is met by stretching a bone; false: the raw joints.
  bool rigid_goals = true;
  // Outputs are fitted to a fixed skeleton and judged as fitted. Where the fit undoes a goal, or
  // where the body is not plausible (a fit residual above an objective's `fit_residual_limit`, or
  // an objective that judges plausibility unmet, such as the data's acceleration bound),
  // up to this many rounds optimise the embeddings again (at final_lr x fit_round_lr_ratio,
  // fit_round_iterations each), then refit: the goals against raw joints + the fit's displacement,
  // the body priors against the raw joints, at fit_round_body_scale x their weight once every goal
  // of the batch holds. Each sample keeps its best round: goals met first, then a plausible body,
  // then the smaller residual. On the val split (eval hsi, 6 samples per task) 6 rounds at a
  // body scale of 10 left the room and the low ceiling 1 failure in 6 each, against 3 and 4 with 4
  // rounds and 6 and 6 with the old rounds (goals only, priors on raw + displacement).
  int fit_rounds = 6;
  int fit_round_iterations = 50;
  double fit_round_lr_ratio = 0.25;
  // ... and while a goal still fails (the body at 1x): a goal the fit undid takes larger steps to
  // win back than a body does to settle. On the val split the main job's path, which the fit
  // pushes past its tolerance on about one sample in four, took 288 -> 275 passes and its feet
  // skated 0.259 -> 0.211 at 0.5; at 1.0 the obstacle course needed more passes (206 -> 225).
  double fit_round_failing_lr_ratio = 0.5;
  double fit_round_body_scale = 10;
  FitRoundScaling fit_round_scaling = FitRoundScaling::kEveryBodyPrior;
  // Then, where a sample's goals still fail, its joints move directly (control/joint_refinement.hpp)
  // and are fitted again; kept only where that scores better.
  JointRefinementJob refinement;
  // The refinement is tried first right after the final stage (where it meets the goals, no fit
  // round is needed), there for at most this many steps: a goal it settles (an arrival past an
  // obstacle) settles in about 50, and a trajectory over every frame, which never settles, ran
  // all 600 there for a body the fit then rejected (the main job's path: 0.5 s of a 2.8 s sample).
  int first_refinement_iterations = 150;
  // Last, where the fit ran without the foot lock (skeleton/foot_lock.hpp), each sample is fitted
  // again with it from its best raw joints and keeps the locked fit where that still meets every
  // goal its unlocked fit met and its body stays as plausible (the lock's edit counts in the fit
  // residual; a body already bent beyond the limit takes it only with no larger residual).
  // Planted feet then stop sliding wherever the goals let them; a lock that would push a foot
  // into an obstacle or bend a leg is not taken.
  bool lock_feet_where_goals_hold = true;
  // Before that, where a sample meets every goal with a plausible body, its embeddings are
  // optimised `skating_round_iterations` more (at final_lr x skating_round_lr_ratio, its own cosine)
  // with a skating prior that allows nothing (control::skating_prior() without a reference) added at
  // `skating_round_weight`, the goals held as the fit moved them and every body prior as before;
  // the sample keeps the refit only where its goals still hold, its body stays plausible and its
  // feet skate less (that prior's loss on the fitted joints), checked `skating_round_checks` times
  // along the way. A goal never pays for it: on the val split the same prior in every stage failed
  // 4 of 144 samples against 1 (bench/results/hsi_skating_val.md). 0: none.
  // 100 iterations at half the final learning rate, refitted once, since 2026-12-22 (200 at a quarter,
  // refitted twice, before): on val under scene goals, 100 fewer decoder passes a sample, and feet skate
  // less on all six tasks (0.41x the unconstrained motion's on average, against 0.50x), no failure
  // either way; a learning rate of 1x in 50 iterations, or 0.67x in 75, skated more on the route
  // tasks (bench/results/hsi_skating_lr_val.md).
  int skating_round_iterations = 100;
  double skating_round_weight = 60;
  double skating_round_lr_ratio = 0.5;
  // Refits (and keeps) after every iterations / checks: each check is one skeleton fit
  // (bench/results/hsi_skating_checks_val.md, bench/results/hsi_skating_lr_val.md).
  int skating_round_checks = 1;
  // The skeleton fit is an inverse-kinematics solve with fixed bones: where a placed target
  // (JointObjective::targets, not a planned route) is within this distance (metres) of where the
  // goals see its joint, the fit is given the target itself there, at the pins' weight, the
  // displacement spread over the frames around it (control/snap_to_targets.hpp), so it closes the
  // last distance the decoder could not. 0: the goals' view of the joint, as decoded. Chosen on
  // val (bench/results/control_fit_snap_val.md, 16 clips): cross joints within tolerance 85.0% ->
  // 97.5% (at 100% density 37.5% -> 87.5%), pelvis 98.8% -> 100%, fewer passes, the same skating
  // and FID; 0.05 m put one cross motion 11 cm off.
  double fit_snap_m = 0.02;
  // MaskControl's Logits Regularizer (METHOD.md 4) steers every unmasking step's logits toward the
  // objectives' joint targets (JointObjective::targets) where the generator has one
  // (model folder's control.ckpt); false: the base transformer alone (`--no-regularizer`).
  bool regularizer = true;
  // Whether planned routes (JointObjective::planned_targets) steer it too. Off: the pelvis-only
  // regularizer bent bodies under routes on the val split (bench/results/hsi_regularizer_val.md:
  // the route tasks' failures 25 -> 62.5 points summed); its gain is on placed targets.
  bool regularizer_on_routes = false;
  // Inside both passes, guidance at CFG 4 undid the branch's steering: one pass from fully masked
  // tokens on val clips, the sampled motion's pelvis L1 to the targets went 10.29 -> 10.43 cm where
  // the conditional pass alone went 8.50 -> 6.98; outside guidance 10.29 -> 8.82, and the regularizer
  // alone in generation took 9% off the error against 5% (bench/results/regularizer_steering_val.md,
  // control_ablation_val_pelvis_outside.md; docs/control.md, "Guidance").
  RegularizerGuidance regularizer_guidance = RegularizerGuidance::kOutsideGuidance;
  // Samples whose goals still fail, or whose body is implausible (ControlReport::plausible), are
  // generated again with this many logits iterations per unmasking step (the rest of the schedule
  // as it is) and keep whichever run is closer to its goals, then the plausible one
  // (control::generate_under_request); 0: no retry. Embedding steps move the motion only
  // near the one the tokens give, so a goal far from it (the main job's 4.5 m path, where the
  // prompt alone walks 8 m straight) needs the tokens themselves chosen under the goals. Chosen on
  // the val split (eval hsi, 8 samples a task, final_lr 0.2): the main job's path fails 87.5% of samples without
  // a retry, 37.5% with 30 logits iterations a step, 0% with 100 (the paper's count); every other
  // task scores the same, as its samples pass the first run or fail it for reasons logits steps
  // do not reach (HSI-2's crouch, which the data has none of). bench/results/hsi_retry.md. At
  // final_lr 0.4 the main job's val samples pass without it; it stays for those that still fail.
  // Implausible bodies were added at final_lr 0.4: one test sample of the main job's 16 met its
  // goals with a right wrist 13.5 cm off its fit and jerking at 0.259 m/frame^2.
  int retry_iterations_per_step = 100;
  // The retry's final stage: embedding iterations after its logits steps (0: final_iterations).
  // The paper's 600: on val (cross joint control, 16 clips, seeds 1-3) dense walking targets the
  // retry's logits steps had steered near were left 0.14-0.37 cm off on average at 100% density
  // by 150 iterations; with 600, 100% density within tolerance 0.938 / 0.688 / 0.812 -> 1.000 /
  // 0.938 / 0.812 and all densities 0.946 -> 0.984, for 7-14% more passes. Only retried samples pay.
  int retry_final_iterations = 600;
  // The paper's schedule: 10 steps x 100 + 600 = 1,600 decoder passes per motion.
  static ControlSchedule reference();
  // maskctl's default: embeddings only, at most 150 decoder passes, at a higher, decaying learning
  // rate (chosen with `maskctl eval control`, bench/results/control_schedules.md); a sample whose
  // goals fail is generated again with 100 logits iterations a step.
  static ControlSchedule fast() { return {}; }
  std::string Validate() const;
  // A stage's learning rate at iteration `it` of `iterations`, from `base` (the cosine above).
  double lr_at(double base, int it, int iterations) const;
};

struct ObjectiveReport {
  std::string name;
  double loss = 0, error = 0;  // error: metres where the objective defines it, else the loss
  double worst = 0;            // the largest violation (= error where the objective gives none)
  bool met = false;
  bool regulariser = false;    // a body prior: reported, not part of all_met
};

struct ControlReport {
  std::vector<ObjectiveReport> objectives;  // on the output motion
  bool all_met = false;
  // The output's body passes the plausibility rules: its fit residual within every objective's
  // `fit_residual_limit` and every plausibility-judging prior satisfied (the data's acceleration
  // bound). A goal met by a bent or jerking body is still a failed sample (eval hsi).
  bool plausible = true;
  int logits_iterations = 0, final_iterations = 0;  // run for the whole batch
  int decoder_passes = 0;                           // forward+backward decoder passes
  int refinement_iterations = 0;                    // joint refinement steps (no decoder pass)
  bool regularized = false;                         // the Logits Regularizer steered the unmasking
  bool retried = false;                             // generated again with logits steps (retry_iterations_per_step)
  double seconds_unmasking = 0, seconds_final = 0;
  double seconds_fit = 0;  // of seconds_final: the skeleton fits (the rest: decoder passes, objectives, refinement)
  int skeleton_fits = 0;   // fits of the whole batch in the final stage
  std::string one_line() const;                     // what `maskctl generate` prints
  nlohmann::json to_json() const;                   // the same, for the JSON summary
};

struct ControlledMotion {
  model::GeneratedMotion motion;  // joints cropped to the requested length
  ControlReport report;
};

class ControlledGenerator {
 public:
  // Freezes the generator's weights (they take no gradient from here on).
  explicit ControlledGenerator(model::Generator& generator);
  // Every request needs the same frames > 0 (objectives are defined on that many frames): each
  // objective sees joints [B, frames, 22, 3], B = reqs.size(), rows in request order.
  std::vector<ControlledMotion> generate(const std::vector<model::GenerateRequest>& reqs, const model::GenerateOptions& opt,
                                         const ControlSchedule& schedule, const std::vector<JointObjective>& objectives);

 private:
  model::Generator& g_;
};

}  // namespace maskctl::control
