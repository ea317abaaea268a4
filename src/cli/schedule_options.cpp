#include "schedule_options.hpp"

#include <map>

#include "commands.hpp"

namespace maskctl::cli {

void add_schedule_options(CLI::App* c, ScheduleOptions& s) {
  c->add_option("--schedule", s.name, "control schedule: fast (embeddings only) or reference (10 x 100 logits + 600 embedding iterations)")
      ->check(CLI::IsMember({"fast", "reference"}))
      ->capture_default_str();
  c->add_option("--iterations-per-step", s.given.iterations_per_step, "logits iterations per unmasking step (overrides --schedule)");
  c->add_option("--final-iterations", s.given.final_iterations, "embedding iterations (overrides --schedule)");
  c->add_option("--retry-final-iterations", s.given.retry_final_iterations,
                "embedding iterations of the retry's final stage, after its logits steps (default 600, the paper's; 0: --final-iterations)");
  c->add_option("--retry-iterations-per-step", s.given.retry_iterations_per_step,
                "samples whose goals fail are generated again with this many logits iterations per unmasking step, keeping the closer "
                "run (default 100 with --schedule fast; 0: no retry)");
  c->add_option("--lr", s.given.lr, "AdamW learning rate on the logits (overrides --schedule)");
  c->add_option("--final-lr", s.given.final_lr, "AdamW learning rate on the embeddings (overrides --schedule)");
  c->add_option("--tau", s.given.tau, "Gumbel-softmax temperature (overrides --schedule)");
  c->add_option("--lr-end-ratio", s.given.lr_end_ratio, "cosine decay of each stage's learning rate to this fraction (1 = constant; overrides --schedule)");
  c->add_option("--fit-rounds", s.given.fit_rounds,
                "rounds of re-optimisation where the skeleton fit undoes a goal or the body is bent (default 6; 0: none)");
  c->add_option("--fit-round-iterations", s.given.fit_round_iterations, "embedding iterations per fit round (default 50)");
  c->add_option("--fit-round-failing-lr-ratio", s.given.fit_round_failing_lr_ratio,
                "the fit rounds' learning rate while a goal still fails, x --final-lr (default 0.5; once the goals hold: 0.25)");
  c->add_option("--fit-round-body-scale", s.given.fit_round_body_scale, "weight of the body priors in the fit rounds once the goals hold, x their own (default 10)");
  c->add_option("--fit-round-scaling", s.fit_round_scaling,
                "which body priors weigh --fit-round-body-scale x in the fit rounds: every (default) or plausibility (bones, rigidity, "
                "accelerations; skating, ground and self-collision stay at 1x)")
      ->check(CLI::IsMember({"every", "plausibility"}));
  c->add_option("--skating-round-iterations", s.given.skating_round_iterations,
                "embedding iterations of the skating round, where a sample's goals hold with a plausible body (default 100; 0: none)");
  c->add_option("--skating-round-checks", s.given.skating_round_checks,
                "refit and keep the skating round's result this many times along its iterations (default 1)");
  c->add_option("--skating-round-lr-ratio", s.given.skating_round_lr_ratio,
                "the skating round's learning rate, x --final-lr (default 0.5)");
  c->add_option("--skating-round-weight", s.given.skating_round_weight, "weight of the skating round's no-allowance skating prior (default 60)");
  c->add_option("--fit-snap", s.given.fit_snap_m,
                "the skeleton fit takes a placed target itself where the joint is within this many metres of it (default 0.02; 0: off)");
  c->add_option("--first-refine-iterations", s.given.first_refinement_iterations,
                "joint refinement steps tried right after the final stage, before any fit round (default 150; 0: none there)");
  c->add_option("--refine-iterations", s.given.refinement.iterations,
                "joint refinement steps where goals still fail after the fit rounds (default 600; 0: none)");
  c->add_flag("--no-goal-foot-lock", s.no_goal_foot_lock,
              "under goals, never try the foot lock (by default each output keeps a locked fit where every goal and a plausible body hold)");
  c->add_option("--final-solver", s.final_solver, "what optimises the code embeddings in the final stage: adamw (default) or lbfgs (Ceres)")
      ->check(CLI::IsMember({"adamw", "lbfgs"}));
  c->add_flag("--no-regularizer", s.no_regularizer,
              "leave out MaskControl's Logits Regularizer (the model folder's control.ckpt) even where the goals give joint targets");
  c->add_flag("--regularizer-on-routes", s.regularizer_on_routes,
              "let planned routes around a scene steer the Logits Regularizer too (by default only placed targets do)");
  c->add_option("--regularizer-guidance", s.regularizer_guidance,
                "how the Logits Regularizer meets classifier-free guidance: outside (default: the base's guided logits plus the "
                "conditional pass's steering) or inside (the paper's: both passes under the control signal)")
      ->check(CLI::IsMember({"outside", "inside"}));
  c->add_flag("--no-rigid-goals", s.no_rigid_goals, "goals see the decoder's raw joints, not their re-boned rigid body (bones may then stretch to meet a goal)");
}

control::ControlSchedule resolve_schedule(const CLI::App* c, const ScheduleOptions& s) {
  control::ControlSchedule sched = s.name == "reference" ? control::ControlSchedule::reference() : control::ControlSchedule::fast();
  if (c->count("--iterations-per-step")) sched.iterations_per_step = s.given.iterations_per_step;
  if (c->count("--final-iterations")) sched.final_iterations = s.given.final_iterations;
  if (c->count("--retry-iterations-per-step")) sched.retry_iterations_per_step = s.given.retry_iterations_per_step;
  if (c->count("--retry-final-iterations")) sched.retry_final_iterations = s.given.retry_final_iterations;
  if (c->count("--lr")) sched.lr = s.given.lr;
  if (c->count("--final-lr")) sched.final_lr = s.given.final_lr;
  if (c->count("--tau")) sched.tau = s.given.tau;
  if (c->count("--lr-end-ratio")) sched.lr_end_ratio = s.given.lr_end_ratio;
  if (c->count("--fit-rounds")) sched.fit_rounds = s.given.fit_rounds;
  if (c->count("--fit-round-iterations")) sched.fit_round_iterations = s.given.fit_round_iterations;
  if (c->count("--fit-round-failing-lr-ratio")) sched.fit_round_failing_lr_ratio = s.given.fit_round_failing_lr_ratio;
  if (c->count("--fit-round-body-scale")) sched.fit_round_body_scale = s.given.fit_round_body_scale;
  if (s.fit_round_scaling == "plausibility") sched.fit_round_scaling = control::FitRoundScaling::kPlausibilityPriors;
  if (s.fit_round_scaling == "every") sched.fit_round_scaling = control::FitRoundScaling::kEveryBodyPrior;
  if (c->count("--skating-round-iterations")) sched.skating_round_iterations = s.given.skating_round_iterations;
  if (c->count("--skating-round-checks")) sched.skating_round_checks = s.given.skating_round_checks;
  if (c->count("--skating-round-lr-ratio")) sched.skating_round_lr_ratio = s.given.skating_round_lr_ratio;
  if (c->count("--skating-round-weight")) sched.skating_round_weight = s.given.skating_round_weight;
  if (c->count("--refine-iterations")) sched.refinement.iterations = s.given.refinement.iterations;
  if (c->count("--first-refine-iterations")) sched.first_refinement_iterations = s.given.first_refinement_iterations;
  if (c->count("--fit-snap")) sched.fit_snap_m = s.given.fit_snap_m;
  if (s.no_rigid_goals) sched.rigid_goals = false;
  if (s.no_goal_foot_lock) sched.lock_feet_where_goals_hold = false;
  if (s.no_regularizer) sched.regularizer = false;
  if (s.regularizer_on_routes) sched.regularizer_on_routes = true;
  if (s.regularizer_guidance == "inside") sched.regularizer_guidance = control::RegularizerGuidance::kInsidePasses;
  if (s.regularizer_guidance == "outside") sched.regularizer_guidance = control::RegularizerGuidance::kOutsideGuidance;
  if (s.final_solver == "lbfgs") sched.final_solver = control::FinalSolver::kLbfgs;
  if (s.final_solver == "adamw") sched.final_solver = control::FinalSolver::kAdamW;
  return sched;
}

void add_route_options(CLI::App* c, goals::RouteOptions& route) {
  static const std::map<std::string, goals::RouteTiming> names{{"even", goals::RouteTiming::kEven}, {"own-pace", goals::RouteTiming::kOwnPace}};
  c->add_option("--route-duck-cost", route.duck_cost,
                "extra cost of a metre of a planned route where the head must duck, in metres walked (0: ducking is free; "
                "large: walk round whatever is in the way at head height)")
      ->check(nonnegative_finite())
      ->capture_default_str();
  c->add_option("--route-timing", route.timing,
                "how a planned route is timed: even (constant speed to each stop) or own-pace (the prompt's own walking pace; "
                "the body arrives early and holds at the last stop)")
      ->transform(CLI::CheckedTransformer(names, CLI::ignore_case))
      ->capture_default_str();
}

}  // namespace maskctl::cli
