#include <functional>
#include <optional>
#include <iostream>

#include "commands.hpp"
#include "body_options.hpp"
#include "schedule_options.hpp"
#include "maskctl/core/json_text.hpp"
#include "maskctl/core/atomic_file.hpp"
#include "maskctl/evaluation/generation_quality.hpp"
#include "maskctl/evaluation/joint_control.hpp"
#include "maskctl/evaluation/regularizer_steering.hpp"
#include "maskctl/evaluation/text_motion.hpp"
#include "maskctl/evaluation/tokenizer_reconstruction.hpp"
#include "maskctl/model/limits.hpp"
#include "maskctl/model/runtime.hpp"
#include "maskctl/model/motion_data.hpp"
#ifdef MASKCTL_HAVE_GEOMETRY
#include "maskctl/evaluation/hsi_benchmark.hpp"
#include "maskctl/evaluation/length_prediction.hpp"
#endif

namespace maskctl::cli {

namespace {

// --out and --json, the same on every `eval` subcommand: JSON and table written whole (temporary
// file, then rename), and one of them printed.
struct Report {
  std::string out;
  bool json = false;
};

void add_report_options(CLI::App* c, Report& r) {
  c->add_option("--out", r.out, "write OUT.json and OUT.md (e.g. bench/results/NAME)");
  c->add_flag("--json", r.json, "print JSON instead of the table");
}

void emit_report(const Report& rep, nlohmann::json j, const std::string& cmd, const std::string& runtime, const char* note,
                 const std::string& md) {
  j["command"] = cmd;
  j["machine"] = runtime;
  j["note"] = note;
  if (!rep.out.empty()) {
    write_text_atomically(rep.out + ".json", json_text(j) + "\n");
    write_text_atomically(rep.out + ".md", md);
  }
  std::cout << (rep.json ? json_text(j) + "\n" : md);
}

std::string command_line(int argc, char** argv) {
  std::string s = "maskctl";
  for (int i = 1; i < argc; ++i) s += std::string(" ") + argv[i];
  return s;
}


// --workers, the same on `eval hsi` and `eval control`: samples at once, one thread each; -1 (not
// given) follows --threads.
void add_workers_option(CLI::App* c, int& workers, const char* what) {
  c->add_option("--workers", workers, std::string(what) + " generated at once, one thread each (default: --threads; the figures do not depend on it)");
}

int resolve_workers(int given, const Globals& g, const char* command) {
  if (given < -1 || given == 0) throw Error(std::string(command) + ": --workers must be >= 1");
  return given > 0 ? given : g.threads;
}

// Every job-backed eval subcommand runs the same way: the runtime line, `prepare` (options that
// need the parsed command line), the job, then the report.
template <class Job>
void run_on_callback(CLI::App* c, std::shared_ptr<Job> job, std::shared_ptr<Report> report, Globals& g, const std::string& cmd,
                     const char* note, std::function<void()> prepare = {}) {
  c->callback([=, &g] {
    std::string runtime = model::configure_runtime(g.threads);
    std::cerr << runtime << "\n";
    if constexpr (requires { job->options.progress; }) job->options.progress = !g.quiet;  // a one-pass protocol has no bar
    if (prepare) prepare();
    auto r = job->Run();
    emit_report(*report, r.to_json(), cmd, runtime, note, r.to_markdown(cmd, runtime));
  });
}

#ifdef MASKCTL_HAVE_GEOMETRY
void add_eval_hsi(CLI::App* e, Globals& g, const std::string& cmd) {
  struct Opts {
    std::string model, data, split = "test", evaluator;
    bool quick = false, no_quality = false;
    std::vector<std::string> specs;
    int workers = -1;
    evaluation::HsiOptions job;
    ScheduleOptions schedule;
    Report report;
  };
  auto o = std::make_shared<Opts>();
  auto* c = e->add_subcommand("hsi", "human-scene interaction (METHOD.md 6.4: HSI-1/2/3) and one task per scene spec: constraint error, failure, penetration, plausibility, time");
  c->add_option("--model", o->model, "model folder (default: the shipped models/default)");
  c->add_option("--data", o->data, "built dataset folder: HSI-1's head heights and the walking/running prompts of its split (without: HSI-1 is skipped, built-in prompts)");
  c->add_option("--split", o->split, "train, val or test")->capture_default_str();
  c->add_option("--samples", o->job.samples, "samples per task")->capture_default_str();
  c->add_flag("--quick", o->quick, "4 samples per task (a quick look; CI runs 1 with --samples 1)");
  c->add_option("--seed", o->job.seed, "first seed (sample i uses seed + i)")->check(integer_at_least(0))->capture_default_str();
  add_workers_option(c, o->workers, "samples");
  c->add_option("--cfg", o->job.cfg, "classifier-free guidance scale")->capture_default_str();
  c->add_option("--tasks", o->job.tasks, "hsi1, hsi2, hsi2_literal, hsi3, scenes (comma-separated; default all)")->delimiter(',');
  add_body_options(c, o->job.body);
  c->add_flag("--foot-lock", o->job.foot_lock, "lock planted feet in every fit of both sides from the start (by default only the controlled output tries it, last, keeping it where the goals and a plausible body hold)");
  c->add_option("--route-weight", o->job.route_weight, "weight of following the planned route")->capture_default_str();
  add_route_options(c, o->job.route);
  c->add_option("--loop-weight", o->job.loop_weight, "the route's weight where it is a loop in a region with no scene (HSI-3)")->capture_default_str();
  c->add_option("--evaluator", o->evaluator, "text-motion evaluator for FID and MM-Dist (default: the model folder's evaluator.ckpt, if any)");
  c->add_flag("--no-quality", o->no_quality, "skip the evaluator's FID and MM-Dist");
  c->add_option("--specs", o->specs, "goal specs, one task each (default: the shipped obstacle_course, room, narrow_gap, low_ceiling and the main job's waypoint_path)")->delimiter(',');
  add_schedule_options(c, o->schedule);
  add_report_options(c, o->report);
  c->callback([o, c, &g, cmd] {
    std::string runtime = model::configure_runtime(g.threads);
    std::cerr << runtime << "\n";
    if (o->quick) o->job.samples = 4;
    o->job.workers = resolve_workers(o->workers, g, "eval hsi");
    o->job.seed_offset = evaluation::split_seed_offset(o->split);
    if (o->specs.empty())
      for (const char* s : {"obstacle_course", "room", "narrow_gap", "low_ceiling", "waypoint_path"}) o->specs.push_back(shipped_path(std::string("objectives/") + s + ".yaml"));
    for (const auto& s : o->specs) o->job.scene_specs.push_back(s);
    o->job.schedule = resolve_schedule(c, o->schedule);
    o->job.progress = !g.quiet;
    if (!o->report.out.empty()) o->job.picture_prefix = o->report.out;  // OUT_<task>.png beside OUT.md
    evaluation::HsiInputs in;
    const std::filesystem::path folder = o->model.empty() ? shipped_path("models/default") : o->model;
    std::optional<model::LoadedEvaluator> evaluator = evaluation::find_evaluator(folder, o->evaluator, o->no_quality);
    if (evaluator) o->job.quality.evaluator = &*evaluator;
    if (!o->data.empty()) {
      model::MotionData data = model::MotionData::load(o->data);
      in = evaluation::hsi_inputs_from_data(data, o->split, o->job.seed);
      if (evaluator) o->job.quality.ground_truth = evaluation::ground_truth_embeddings(*evaluator, data, o->split);
    }
    if (in.prompts.empty())
      in.prompts = {{"a person walks forward", 120}, {"a person runs forward", 100}, {"a person walks forward and turns left", 140},
                 {"a person jogs forward", 120}};
    auto gen = model::Generator::load(folder);
    auto r = evaluation::run_hsi_benchmark(gen, in.prompts, in.head, o->job);
    emit_report(o->report, r.to_json(), cmd, runtime, "this project's model and data; not HumanML3D numbers",
                r.to_markdown(cmd, runtime));
  });
}
#endif

}  // namespace

void add_eval(CLI::App& app, Globals& g, int argc, char** argv) {
  auto* e = app.add_subcommand("eval", "measure trained models on the held-out split");
  e->require_subcommand(1);
  auto job = std::make_shared<evaluation::EvalTokenizerJob>();
  auto tok_report = std::make_shared<Report>();
  auto* t = e->add_subcommand("tokenizer", "reconstruction MPJPE (global, root-aligned, per joint), FID_k, FID_g, foot skating");
  t->add_option("--tokenizer", job->tokenizer, "tokenizer checkpoint")->required();
  t->add_option("--data", job->data, "built dataset folder")->required();
  t->add_option("--split", job->options.split, "train, val or test")->capture_default_str();
  t->add_option("--max-rows", job->options.max_rows, "rows per clip (multiple of 4)")->capture_default_str();
  t->add_option("--quantizers", job->options.quantizers, "decode only the first Q quantizer layers (0 = all)")->capture_default_str();
  std::map<std::string, evaluation::TrueRoot> true_roots;
  for (auto r : {evaluation::TrueRoot::kNone, evaluation::TrueRoot::kYawRate, evaluation::TrueRoot::kVelocity, evaluation::TrueRoot::kAll})
    true_roots[evaluation::true_root_name(r)] = r;
  t->add_option("--true-root", job->options.true_root,
                "replace the reconstruction's root channels by the ground truth's before recovering joints: none, yaw-rate, velocity, all "
                "(how much of the global error is root drift)")
      ->transform(CLI::CheckedTransformer(true_roots));
  add_report_options(t, *tok_report);
  std::string cmd = command_line(argc, argv);
  run_on_callback(t, job, tok_report, g, cmd, "this project's tokenizer and data, not HumanML3D numbers");

  auto gj = std::make_shared<evaluation::EvalGenerationJob>();
  auto gen_report = std::make_shared<Report>();
  auto* gc = e->add_subcommand("generate", "unconstrained generation vs ground truth: FID_k, FID_g, foot skating, max acceleration, latency");
  gc->add_option("--model", gj->model, "model folder (tokenizer.ckpt, t2m.ckpt, residual.ckpt)")->required();
  gc->add_option("--data", gj->data, "built dataset folder")->required();
  gc->add_option("--split", gj->options.clips.split, "train, val or test")->capture_default_str();
  gc->add_option("--samples", gj->options.clips.count, "clips to generate for (0 = all)")->capture_default_str();
  gc->add_option("--batch", gj->options.batch, "prompts per generation batch")->capture_default_str();
  gc->add_option("--seed", gj->options.seed, "random seed")->check(integer_at_least(0))->capture_default_str();
  gc->add_option("--cfg", gj->options.cfg, "classifier-free guidance scale")->capture_default_str();
  gc->add_option("--cfg-residual", gj->options.cfg_residual, "CFG scale of the residual layers")->capture_default_str();
  gc->add_option("--residual-layers", gj->options.residual_layers, "residual layers drawn and decoded (-1 = all)")->capture_default_str();
  gc->add_flag("--no-foot-lock{false}", gj->options.foot_lock, "fit outputs without locking planted feet");
  gc->add_option("--foot-lock-knee", gj->options.foot_lock_knee, "where the foot lock puts a locked leg's knee: ik (two-bone, the leg's own lengths) or half (half the foot's move)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, KneeEdit>{{"ik", KneeEdit::kTwoBoneIk}, {"half", KneeEdit::kHalfShift}}, CLI::ignore_case));
  gc->add_option("--fit-smoothness", gj->options.fit_smoothness, "skeleton fit: weight of the rotation-smoothness prior (m per radian)")->capture_default_str();
  gc->add_option("--fit-twist", gj->options.fit_twist, "skeleton fit: weight of the bone-twist prior")->capture_default_str();
  gc->add_option("--fit-hinge", gj->options.fit_hinge, "skeleton fit: weight of the knee/elbow hinge prior")->capture_default_str();
  gc->add_option("--fit-focus-above", gj->options.fit_focus_above, "skeleton fit: refit frames with a joint farther than this from its target, weighting it up (metres, 0 = off)")->capture_default_str();
  gc->add_option("--fit-focus-rounds", gj->options.fit_focus_rounds, "skeleton fit: reweighted solves per such frame at most")->capture_default_str();
  gc->add_option("--fit-iterations", gj->options.fit_iterations, "skeleton fit: solver iterations per frame and pass")->capture_default_str();
  gc->add_option("--pictures", gj->options.pictures, "draw the first samples into this folder as pose strips (capture, network, fitted)");
  gc->add_option("--picture-count", gj->options.picture_count, "how many samples --pictures draws")->capture_default_str();
  add_report_options(gc, *gen_report);
  run_on_callback(gc, gj, gen_report, g, cmd,
                  "this project's model and data; hand-crafted features, not a learned evaluator; not HumanML3D numbers");

  auto lj = std::make_shared<evaluation::EvalLengthJob>();
  auto len_report = std::make_shared<Report>();
  auto* lc = e->add_subcommand("length", "the length head (what generate makes without --length) against the held-out clips' lengths: mode, median and mean of its distribution");
  lc->add_option("--model", lj->model, "model folder (tokenizer.ckpt, t2m.ckpt, residual.ckpt)")->required();
  lc->add_option("--data", lj->data, "built dataset folder")->required();
  lc->add_option("--split", lj->options.clips.split, "train, val or test")->capture_default_str();
  lc->add_option("--samples", lj->options.clips.count, "clips (0 = all)")->capture_default_str();
  lc->add_option("--seed", lj->options.seed, "random seed of the clips drawn")->check(integer_at_least(0))->capture_default_str();
  add_report_options(lc, *len_report);
  run_on_callback(lc, lj, len_report, g, cmd, "this project's model and data");

  auto rj = std::make_shared<evaluation::EvalRegularizerJob>();
  auto reg_report = std::make_shared<Report>();
  auto* rc = e->add_subcommand("regularizer",
                               "how far the Logits Regularizer steers one pass of the masked transformer, by mask ratio, without guidance and "
                               "with the signal inside or outside classifier-free guidance");
  rc->add_option("--model", rj->model, "model folder with control.ckpt (and tokenizer.ckpt, t2m.ckpt, residual.ckpt)")->required();
  rc->add_option("--data", rj->data, "built dataset folder")->required();
  rc->add_option("--split", rj->options.split, "train, val or test")->capture_default_str();
  rc->add_option("--mask-ratios", rj->options.mask_ratios, "fractions of each clip's codes masked, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  rc->add_option("--cfg", rj->options.cfg, "classifier-free guidance scale")->capture_default_str();
  rc->add_option("--batches", rj->options.batches, "batches per mask ratio")->capture_default_str();
  rc->add_option("--batch", rj->options.batch, "clips per batch")->capture_default_str();
  rc->add_option("--seed", rj->options.seed, "random seed")->check(integer_at_least(0))->capture_default_str();
  add_report_options(rc, *reg_report);
  run_on_callback(rc, rj, reg_report, g, cmd, "this project's model and data; not HumanML3D numbers");

  auto tj = std::make_shared<evaluation::EvalTextMotionJob>();
  auto tm_report = std::make_shared<Report>();
  auto* tc = e->add_subcommand("text-motion", "learnt-evaluator metrics: R-precision top-1/2/3, FID, MM-Dist, diversity, ground truth vs generated");
  tc->add_option("--evaluator", tj->evaluator, "evaluator checkpoint (maskctl train evaluator)")->required();
  tc->add_option("--data", tj->data, "built dataset folder")->required();
  tc->add_option("--model", tj->model, "generator folder (tokenizer.ckpt, t2m.ckpt, residual.ckpt); omit for ground truth only");
  tc->add_option("--split", tj->options.clips.split, "train, val or test")->capture_default_str();
  tc->add_option("--repeats", tj->options.repeats, "repeats for the 95% interval")->capture_default_str();
  tc->add_option("--batch", tj->options.batch, "R-precision batch size")->capture_default_str();
  tc->add_option("--gen-batch", tj->options.gen_batch, "prompts per generation call")->capture_default_str();
  tc->add_option("--samples", tj->options.clips.count, "pairs per repeat (0 = the whole split, in whole batches)")->capture_default_str();
  tc->add_option("--diversity-pairs", tj->options.diversity_pairs, "random pairs for diversity")->capture_default_str();
  tc->add_option("--seed", tj->options.seed, "random seed")->check(integer_at_least(0))->capture_default_str();
  tc->add_option("--cfg", tj->options.cfg, "classifier-free guidance scale")->capture_default_str();
  tc->add_option("--cfg-residual", tj->options.cfg_residual, "CFG scale of the residual layers")->capture_default_str();
  add_report_options(tc, *tm_report);
  run_on_callback(tc, tj, tm_report, g, cmd, "this project's evaluator trained on this project's data; not HumanML3D numbers");
  auto cj = std::make_shared<evaluation::EvalControlJob>();
  auto ctl_report = std::make_shared<Report>();
  auto ctl_sched = std::make_shared<ScheduleOptions>();
  auto* cc = e->add_subcommand("control", "joint control on held-out clips (OmniControl protocol): Avg./Loc./Traj. err per density, foot skating, time");
  cc->add_option("--model", cj->model, "model folder (default: the shipped models/default)");
  cc->add_option("--data", cj->data, "built dataset folder")->required();
  cc->add_option("--split", cj->options.clips.split, "train, val or test")->capture_default_str();
  cc->add_option("--samples", cj->options.clips.count, "clips (0 = all)")->capture_default_str();
  cc->add_option("--joints", cj->options.joints, "pelvis, left_foot, right_foot, head, left_wrist, right_wrist or cross")->capture_default_str();
  cc->add_option("--densities", cj->options.densities, "keyframe counts N or percentages P%, comma-separated")->delimiter(',')->capture_default_str();
  cc->add_option("--tolerance", cj->options.tolerance, "a motion is within tolerance when every target is this close (metres); the optimiser stops at half of it")->capture_default_str();
  cc->add_option("--seed", cj->options.seed, "random seed")->check(integer_at_least(0))->capture_default_str();
  cc->add_option("--cfg", cj->options.cfg, "classifier-free guidance scale")->capture_default_str();
  auto ctl_workers = std::make_shared<int>(-1);
  add_workers_option(cc, *ctl_workers, "clips");
  cc->add_flag("--physical", cj->options.physical, "also optimise the physical goals: feet that do not skate, no self-collision (docs/goals.md)");
  cc->add_option("--evaluator", cj->evaluator, "text-motion evaluator for FID, R-precision and MM-Dist (default: the model folder's evaluator.ckpt, if any)");
  cc->add_flag("--no-quality", cj->no_quality, "skip the evaluator's FID, R-precision and MM-Dist");
  auto ablation = std::make_shared<bool>(false);
  cc->add_flag("--ablation", *ablation,
               "MaskControl's ablation in one run (METHOD.md 5.4): no control, without the Logits Regularizer, without the optimisation, full");
  add_schedule_options(cc, *ctl_sched);
  add_report_options(cc, *ctl_report);
  cc->callback([=, &g] {
    std::string runtime = model::configure_runtime(g.threads);
    std::cerr << runtime << "\n";
    cj->options.progress = !g.quiet;
    cj->options.workers = resolve_workers(*ctl_workers, g, "eval control");
    if (cj->model.empty()) cj->model = shipped_path("models/default");
    cj->options.schedule = resolve_schedule(cc, *ctl_sched);
    const char* note = "this project's model and data; not HumanML3D numbers";
    if (*ablation) {
      auto r = cj->RunAblation();
      emit_report(*ctl_report, r.to_json(), cmd, runtime, note, r.to_markdown(cmd, runtime));
    } else {
      auto r = cj->Run();
      emit_report(*ctl_report, r.to_json(), cmd, runtime, note, r.to_markdown(cmd, runtime));
    }
  });
#ifdef MASKCTL_HAVE_GEOMETRY
  add_eval_hsi(e, g, cmd);
#endif
}

}  // namespace maskctl::cli
