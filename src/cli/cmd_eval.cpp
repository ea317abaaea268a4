#include <array>
#include <iomanip>
#include <random>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "maskctl/control/evaluate_control.hpp"
#include "schedule_options.hpp"
#include "maskctl/core/atomic_file.hpp"
#include "maskctl/model/evaluate_generation.hpp"
#include "maskctl/model/evaluate_text_motion.hpp"
#include "maskctl/model/evaluate_tokenizer.hpp"
#include "maskctl/model/limits.hpp"
#include "maskctl/model/runtime.hpp"
#include "maskctl/skeleton/smpl22.hpp"
#include "maskctl/data/dataset_file.hpp"
#include "maskctl/model/motion_data.hpp"
#ifdef MASKCTL_HAVE_GEOMETRY
#include "maskctl/evaluation/hsi_benchmark.hpp"
#endif

namespace maskctl::cli {

namespace {

std::string tokenizer_markdown(const model::EvalTokenizerJob& job, const model::EvalTokenizerJob::Result& r, const std::string& cmd,
                               const std::string& runtime) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2);
  o << "# Tokenizer reconstruction quality (" << job.split << " split)\n\n"
    << "Command: `" << cmd << "`\n\nMachine: " << runtime << "\n\n"
    << "This project's tokenizer on this project's data (Bandai Namco Research Motion, built with\n"
    << "`maskctl data build`), first " << job.max_rows << " rows (" << job.max_rows / kMotionFps << " s) of each clip; not HumanML3D numbers.\n\n"
    << "| metric | value |\n| --- | --- |\n"
    << "| clips | " << r.clips << " |\n| frames | " << r.frames << " |\n"
    << "| MPJPE, global (mm) | " << r.mpjpe_mm << " |\n"
    << "| MPJPE, root-aligned (mm) | " << r.root_aligned_mm << " |\n"
    << "| FID_k (kinetic) | " << r.fid_k << " |\n| FID_g (geometric) | " << r.fid_g << " |\n"
    << "| foot skating, ground truth | " << std::setprecision(4) << r.foot_skate_gt << " |\n"
    << "| foot skating, reconstruction | " << r.foot_skate_recon << " |\n\n" << std::setprecision(1)
    << "| joint | MPJPE global (mm) | root-aligned (mm) |\n| --- | --- | --- |\n";
  for (int k = 0; k < 22; ++k)
    o << "| " << smpl22::kNames[size_t(k)] << " | " << r.per_joint_mm[size_t(k)] << " | " << r.per_joint_root_aligned_mm[size_t(k)] << " |\n";
  return o.str();
}

std::string text_motion_markdown(const model::EvalTextMotionJob& job, const model::EvalTextMotionJob::Result& r, const std::string& cmd,
                                 const std::string& runtime) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3);
  auto cell = [&](const eval::MeanInterval& m) {
    std::ostringstream c;
    c << std::fixed << std::setprecision(3) << m.mean << " ± " << m.half_width;
    return c.str();
  };
  o << "# Text-motion metrics (" << job.split << " split)\n\nCommand: `" << cmd << "`\n\nMachine: " << runtime << "\n\n"
    << "**This project's evaluator (`maskctl train evaluator`, trained on this project's train split) on this\n"
    << "project's data (Bandai Namco Research Motion); not HumanML3D numbers and not comparable with them.**\n\n"
    << r.samples_per_repeat << " (caption, motion) pairs per repeat, " << r.repeats << " repeats (each a fresh shuffle, caption draw"
    << (r.has_generated ? " and generation" : "") << "); R-precision in batches of " << job.batch
    << "; mean ± 95% interval (1.96 std / sqrt(repeats)).\n\n"
    << "| metric | ground truth |" << (r.has_generated ? " generated |" : "") << "\n| --- | --- |" << (r.has_generated ? " --- |" : "") << "\n";
  auto row = [&](const char* name, const eval::MeanInterval& a, const eval::MeanInterval& b) {
    o << "| " << name << " | " << cell(a) << " |" << (r.has_generated ? " " + cell(b) + " |" : "") << "\n";
  };
  row("R-precision top-1", r.ground_truth.top1, r.generated.top1);
  row("R-precision top-2", r.ground_truth.top2, r.generated.top2);
  row("R-precision top-3", r.ground_truth.top3, r.generated.top3);
  row("FID (vs ground truth)", r.ground_truth.fid, r.generated.fid);
  row("MM-Dist", r.ground_truth.mm_dist, r.generated.mm_dist);
  row("Diversity", r.ground_truth.diversity, r.generated.diversity);
  if (r.has_generated)
    o << "\nGenerated top-3 / ground-truth top-3: " << r.generated.top3.mean / r.ground_truth.top3.mean << " (target >= 0.9).\n"
      << "Generation: " << std::setprecision(1) << r.generation_ms_per_sample << " ms per sample (batch " << job.gen_batch << ").\n";
  return o.str();
}

std::string generation_markdown(const model::EvalGenerationJob& job, const model::EvalGenerationJob::Result& r, const std::string& cmd,
                                const std::string& runtime) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(4);
  o << "# Unconstrained generation vs ground truth (" << job.split << " split)\n\nCommand: `" << cmd << "`\n\nMachine: " << runtime
    << "\n\nThis project's model on this project's data (Bandai Namco Research Motion); FID_k / FID_g use the\n"
    << "hand-crafted kinetic and geometric features of src/eval/motion_metrics.cpp, not a learned evaluator,\n"
    << "and are not HumanML3D numbers. One caption per clip, at the clip's length (at most " << model::kMaxFrames << " frames).\n\n"
    << "| metric | ground truth | generated |\n| --- | --- | --- |\n"
    << "| samples | " << r.samples << " | " << r.samples << " |\n"
    << "| FID_k (vs ground truth) | 0 | " << r.fid_k << " |\n| FID_g (vs ground truth) | 0 | " << r.fid_g << " |\n"
    << "| foot skating ratio | " << r.foot_skate_gt << " | " << r.foot_skate_gen << " |\n"
    << "| max acceleration (m/frame^2) | " << r.max_accel_gt << " | " << r.max_accel_gen << " |\n"
    << "| generation latency (ms/sample, batch " << job.batch << ") | | " << std::setprecision(1) << r.ms_per_sample << " |\n";
  return o.str();
}

std::string control_markdown(const control::EvalControlJob& job, const control::EvalControlJob::Result& r, const std::string& cmd,
                             const std::string& runtime) {
  const auto& s = job.schedule;
  std::ostringstream o;
  o << "# Joint control (" << job.joints << ", " << job.split << " split)\n\nCommand: `" << cmd << "`\n\nMachine: " << runtime << "\n\n"
    << "The OmniControl protocol as MaskControl uses it (METHOD.md 6.1) on this project's model and data (Bandai Namco\n"
    << "Research Motion), not HumanML3D numbers: targets are each test clip's own global joints at frames drawn\n"
    << "uniformly inside its length (at most " << model::kMaxFrames << " frames), one of its captions the prompt. Schedule: " << s.iterations_per_step
    << " logits iterations per step at lr " << s.lr << ", " << s.final_iterations << " embedding iterations at lr " << s.final_lr;
  if (s.lr_end_ratio < 1) o << " (each cosine-decayed to " << s.lr_end_ratio << "x)";
  else o << " (constant)";
  o << ", early stop at " << job.tolerance << " m (batch: every motion of it).\nNo Logits Regularizer (not trained yet). Uncontrolled: the same prompt and "
    << "seed without control, scored against the same targets. The densities of one clip run as one batch; seconds per\n"
    << "motion = the batch's time / its size.\n\n"
    << "| density | motions | Avg. err (cm) | Loc. err | Traj. err (0.5 m) | Traj. err (0.2 m) | within tolerance | foot skate |"
    << " decoder passes | s/motion | uncontrolled Avg. err (cm) | uncontrolled Traj. err |\n"
    << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n" << std::fixed;
  auto row = [&](const control::EvalControlJob::Row& w) {
    o << "| " << w.density << " | " << w.motions << " | " << std::setprecision(2) << 100 * w.controlled.avg << " ± " << 100 * w.avg_err_half_width
      << " | " << std::setprecision(4) << w.controlled.loc << " | " << w.controlled.traj << " | " << w.controlled.traj_20cm << " | "
      << std::setprecision(3) << w.met_fraction << " | " << std::setprecision(4) << w.foot_skate << " (" << w.foot_skate_uncontrolled
      << " uncontrolled, " << w.foot_skate_ground_truth << " ground truth) | " << std::setprecision(0) << w.decoder_passes << " | " << std::setprecision(2) << w.seconds_per_motion << " | "
      << 100 * w.uncontrolled.avg << " | " << std::setprecision(4) << w.uncontrolled.traj << " |\n";
  };
  for (const auto& w : r.rows) row(w);
  row(r.mean);
  return o.str();
}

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
    write_text_atomically(rep.out + ".json", j.dump(2) + "\n");
    write_text_atomically(rep.out + ".md", md);
  }
  std::cout << (rep.json ? j.dump(2) + "\n" : md);
}

std::string command_line(int argc, char** argv) {
  std::string s = "maskctl";
  for (int i = 1; i < argc; ++i) s += std::string(" ") + argv[i];
  return s;
}


#ifdef MASKCTL_HAVE_GEOMETRY
// HSI prompts and head targets from a built dataset's split (originals only), in a seeded order.
void hsi_inputs_from_data(const std::string& dir, const std::string& split, uint64_t seed, std::vector<evaluation::HsiPrompt>& prompts,
                          std::vector<evaluation::HeadTargets>& head) {
  auto data = model::MotionData::load(dir);
  std::mt19937_64 rng(seed);
  for (int i : data.evaluation_clips(data::split_from_name(split), 51, 0, rng)) {
    const auto& c = data.clips[size_t(i)];
    if (c.captions.empty()) continue;
    const int L = std::min<int>(int(c.joints.size(0)), model::kMaxFrames);
    evaluation::HeadTargets h;
    h.prompt = {c.captions[0], L};
    for (int k = 0; k < 3; ++k) h.heights[size_t(k)] = c.joints[std::array<int, 3>{0, L / 2, L - 1}[size_t(k)]][smpl22::kHead][1].item<double>();
    head.push_back(h);
    const auto& t = c.captions[0];
    if (t.find("walk") != std::string::npos || t.find("run") != std::string::npos || t.find("jog") != std::string::npos)
      prompts.push_back({t, std::max(52, L)});
  }
}

void add_eval_hsi(CLI::App* e, Globals& g, const std::string& cmd) {
  struct Opts {
    std::string model, data, split = "test";
    bool quick = false;
    std::vector<std::string> specs;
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
  c->add_flag("--quick", o->quick, "4 samples per task (what CI runs)");
  c->add_option("--seed", o->job.seed, "first seed (sample i uses seed + i)")->capture_default_str();
  c->add_option("--tasks", o->job.tasks, "hsi1, hsi2, hsi2_literal, hsi3, scenes (comma-separated; default all)")->delimiter(',');
  c->add_option("--body-weight", o->job.body.weight, "weight of the body priors against the goals")->capture_default_str();
  c->add_option("--route-weight", o->job.route_weight, "weight of following the planned route")->capture_default_str();
  c->add_option("--specs", o->specs, "goal specs with a scene, one task each (default: the shipped obstacle_course, room, narrow_gap, low_ceiling)")->delimiter(',');
  add_schedule_options(c, o->schedule);
  add_report_options(c, o->report);
  c->callback([o, c, &g, cmd] {
    std::string runtime = model::configure_runtime(g.threads);
    std::cerr << runtime << "\n";
    if (o->quick) o->job.samples = 4;
    if (o->specs.empty())
      for (const char* s : {"obstacle_course", "room", "narrow_gap", "low_ceiling"}) o->specs.push_back(shipped_path(std::string("objectives/") + s + ".yaml"));
    for (const auto& s : o->specs) o->job.scene_specs.push_back(s);
    o->job.schedule = resolve_schedule(c, o->schedule);
    o->job.progress = !g.quiet;
    std::vector<evaluation::HsiPrompt> prompts;
    std::vector<evaluation::HeadTargets> head;
    if (!o->data.empty()) hsi_inputs_from_data(o->data, o->split, o->job.seed, prompts, head);
    if (prompts.empty())
      prompts = {{"a person walks forward", 120}, {"a person runs forward", 100}, {"a person walks forward and turns left", 140},
                 {"a person jogs forward", 120}};
    auto gen = model::Generator::load(o->model.empty() ? shipped_path("models/default") : o->model);
    auto r = evaluation::run_hsi_benchmark(gen, prompts, head, o->job);
    emit_report(o->report, r.to_json(), cmd, runtime, "this project's model and data, no Logits Regularizer; not HumanML3D numbers",
                r.to_markdown(cmd, runtime));
  });
}
#endif

}  // namespace

void add_eval(CLI::App& app, Globals& g, int argc, char** argv) {
  auto* e = app.add_subcommand("eval", "measure trained models on the held-out split");
  e->require_subcommand(1);
  auto job = std::make_shared<model::EvalTokenizerJob>();
  auto tok_report = std::make_shared<Report>();
  auto* t = e->add_subcommand("tokenizer", "reconstruction MPJPE (global, root-aligned, per joint), FID_k, FID_g, foot skating");
  t->add_option("--tokenizer", job->tokenizer, "tokenizer checkpoint")->required();
  t->add_option("--data", job->data, "built dataset folder")->required();
  t->add_option("--split", job->split, "train, val or test")->capture_default_str();
  t->add_option("--max-rows", job->max_rows, "rows per clip (multiple of 4)")->capture_default_str();
  add_report_options(t, *tok_report);
  std::string cmd = command_line(argc, argv);
  t->callback([job, tok_report, &g, cmd] {
    std::string runtime = model::configure_runtime(g.threads);
    std::cerr << runtime << "\n";
    auto r = job->Run();
    emit_report(*tok_report, r.to_json(), cmd, runtime, "this project's tokenizer and data, not HumanML3D numbers",
                tokenizer_markdown(*job, r, cmd, runtime));
  });

  auto gj = std::make_shared<model::EvalGenerationJob>();
  auto gen_report = std::make_shared<Report>();
  auto* gc = e->add_subcommand("generate", "unconstrained generation vs ground truth: FID_k, FID_g, foot skating, max acceleration, latency");
  gc->add_option("--model", gj->model, "model folder (tokenizer.ckpt, t2m.ckpt, residual.ckpt)")->required();
  gc->add_option("--data", gj->data, "built dataset folder")->required();
  gc->add_option("--split", gj->split, "train, val or test")->capture_default_str();
  gc->add_option("--samples", gj->samples, "clips to generate for (0 = all)")->capture_default_str();
  gc->add_option("--batch", gj->batch, "prompts per generation batch")->capture_default_str();
  gc->add_option("--seed", gj->seed, "random seed")->capture_default_str();
  gc->add_option("--cfg", gj->cfg, "classifier-free guidance scale")->capture_default_str();
  add_report_options(gc, *gen_report);
  gc->callback([gj, gen_report, &g, cmd] {
    std::string runtime = model::configure_runtime(g.threads);
    std::cerr << runtime << "\n";
    auto r = gj->Run();
    emit_report(*gen_report, r.to_json(), cmd, runtime, "this project's model and data; hand-crafted features, not a learned evaluator; not HumanML3D numbers",
                generation_markdown(*gj, r, cmd, runtime));
  });

  auto tj = std::make_shared<model::EvalTextMotionJob>();
  auto tm_report = std::make_shared<Report>();
  auto* tc = e->add_subcommand("text-motion", "learnt-evaluator metrics: R-precision top-1/2/3, FID, MM-Dist, diversity, ground truth vs generated");
  tc->add_option("--evaluator", tj->evaluator, "evaluator checkpoint (maskctl train evaluator)")->required();
  tc->add_option("--data", tj->data, "built dataset folder")->required();
  tc->add_option("--model", tj->model, "generator folder (tokenizer.ckpt, t2m.ckpt, residual.ckpt); omit for ground truth only");
  tc->add_option("--split", tj->split, "train, val or test")->capture_default_str();
  tc->add_option("--repeats", tj->repeats, "repeats for the 95% interval")->capture_default_str();
  tc->add_option("--batch", tj->batch, "R-precision batch size")->capture_default_str();
  tc->add_option("--gen-batch", tj->gen_batch, "prompts per generation call")->capture_default_str();
  tc->add_option("--samples", tj->max_samples, "pairs per repeat (0 = the whole split, in whole batches)")->capture_default_str();
  tc->add_option("--diversity-pairs", tj->diversity_pairs, "random pairs for diversity")->capture_default_str();
  tc->add_option("--seed", tj->seed, "random seed")->capture_default_str();
  tc->add_option("--cfg", tj->cfg, "classifier-free guidance scale")->capture_default_str();
  add_report_options(tc, *tm_report);
  tc->callback([tj, tm_report, &g, cmd] {
    std::string runtime = model::configure_runtime(g.threads);
    std::cerr << runtime << "\n";
    tj->progress = !g.quiet;
    auto r = tj->Run();
    emit_report(*tm_report, r.to_json(), cmd, runtime, "this project's evaluator trained on this project's data; not HumanML3D numbers",
                text_motion_markdown(*tj, r, cmd, runtime));
  });
  auto cj = std::make_shared<control::EvalControlJob>();
  auto ctl_report = std::make_shared<Report>();
  auto ctl_sched = std::make_shared<ScheduleOptions>();
  auto* cc = e->add_subcommand("control", "joint control on held-out clips (OmniControl protocol): Avg./Loc./Traj. err per density, foot skating, time");
  cc->add_option("--model", cj->model, "model folder (default: the shipped models/default)");
  cc->add_option("--data", cj->data, "built dataset folder")->required();
  cc->add_option("--split", cj->split, "train, val or test")->capture_default_str();
  cc->add_option("--samples", cj->samples, "clips (0 = all)")->capture_default_str();
  cc->add_option("--joints", cj->joints, "pelvis, left_foot, right_foot, head, left_wrist, right_wrist or cross")->capture_default_str();
  cc->add_option("--densities", cj->densities, "keyframe counts N or percentages P%, comma-separated")->delimiter(',')->capture_default_str();
  cc->add_option("--tolerance", cj->tolerance, "early stop once every target is this close (metres)")->capture_default_str();
  cc->add_option("--seed", cj->seed, "random seed")->capture_default_str();
  cc->add_option("--cfg", cj->cfg, "classifier-free guidance scale")->capture_default_str();
  add_schedule_options(cc, *ctl_sched);
  add_report_options(cc, *ctl_report);
  cc->callback([cj, ctl_report, ctl_sched, cc, &g, cmd] {
    std::string runtime = model::configure_runtime(g.threads);
    std::cerr << runtime << "\n";
    if (cj->model.empty()) cj->model = shipped_path("models/default");
    cj->schedule = resolve_schedule(cc, *ctl_sched);
    cj->progress = !g.quiet;
    auto r = cj->Run();
    emit_report(*ctl_report, r.to_json(), cmd, runtime, "this project's model and data, no Logits Regularizer; not HumanML3D numbers",
                control_markdown(*cj, r, cmd, runtime));
  });
#ifdef MASKCTL_HAVE_GEOMETRY
  add_eval_hsi(e, g, cmd);
#endif
}

}  // namespace maskctl::cli
