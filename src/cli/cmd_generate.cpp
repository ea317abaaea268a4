#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "schedule_options.hpp"
#include "maskctl/control/controlled_generator.hpp"
#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/model/runtime.hpp"
#include "maskctl/skeleton/motion_export.hpp"
#ifdef MASKCTL_HAVE_GEOMETRY
#include "maskctl/control/goal_objective.hpp"
#endif

namespace maskctl::cli {

// `text#length` lines (length in frames, or NA for the model's choice).
static std::vector<model::GenerateRequest> read_prompts(const std::string& path) {
  std::istringstream in(read_text_file(path));
  std::vector<model::GenerateRequest> r;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    auto h = line.rfind('#');
    model::GenerateRequest q;
    q.prompt = line.substr(0, h);
    if (h != std::string::npos) {
      std::string len = line.substr(h + 1);
      if (len != "NA") {
        char* end = nullptr;
        long v = std::strtol(len.c_str(), &end, 10);
        if (len.empty() || *end || v < 4 || v > 196)
          throw Error({path, ln}, "length must be a frame count in 4..196 or NA, found '" + len + "'");
        q.frames = int(v);
      }
    }
    r.push_back(q);
  }
  if (r.empty()) throw Error({path}, "no prompts in file");
  return r;
}

void add_generate(CLI::App& app, Globals& g) {
  struct Opts {
    std::string prompt, prompts, out = "out/motion", model;
    int length = -1, samples = 1;
    double seconds = -1;
    model::GenerateOptions gen;
    bool json = false;
    // control
    std::vector<std::string> waypoints;
    std::string goals;
    double tolerance = 0.01;
    ScheduleOptions schedule;
    bool controlled() const { return !waypoints.empty() || !goals.empty(); }
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("generate", "text -> motion: writes OUT.npy [T,22,3], OUT.bvh and OUT.json per sample");
  auto* p1 = c->add_option("--prompt", o->prompt, "text prompt");
  auto* p2 = c->add_option("--prompts", o->prompts, "file with one text#length per line (#NA: the model chooses)");
  p1->excludes(p2);
  c->add_option("--length", o->length, "frames at 20 fps (4..196); default: the model chooses");
  c->add_option("--seconds", o->seconds, "length in seconds (alternative to --length)");
  c->add_option("--seed", o->gen.seed, "random seed")->capture_default_str();
  c->add_option("--num-samples", o->samples, "samples per prompt")->capture_default_str();
  c->add_option("--cfg", o->gen.cfg, "classifier-free guidance scale")->capture_default_str();
  c->add_option("--cfg-residual", o->gen.cfg_residual, "CFG scale of the residual layers")->capture_default_str();
  c->add_option("--temperature", o->gen.temperature, "sampling temperature")->capture_default_str();
  c->add_option("--topk-ratio", o->gen.topk_ratio, "top-k filter ratio (0.9 keeps 10% of codes)")->capture_default_str();
  c->add_option("--steps", o->gen.steps, "MaskGIT unmasking steps")->capture_default_str();
  c->add_option("--out", o->out, "output stem (index appended for several samples)")->capture_default_str();
  c->add_option("--model", o->model, "model folder with tokenizer.ckpt, t2m.ckpt, residual.ckpt");
  c->add_flag("--json", o->json, "print a JSON summary");
  c->add_option("--waypoint", o->waypoints, "joint target JOINT:FRAME:X,Y,Z (SMPL name or index, frame at 20 fps, metres; repeatable)");
#ifdef MASKCTL_HAVE_GEOMETRY
  c->add_option("--goals", o->goals, "goal spec YAML (docs/goals.md); its scene, prompt and length are used unless given here");
#endif
  c->add_option("--tolerance", o->tolerance, "waypoint tolerance in metres")->capture_default_str();
  add_schedule_options(c, o->schedule);
  c->callback([o, &g, c] {
#ifdef MASKCTL_HAVE_GEOMETRY
    std::shared_ptr<goals::CompiledGoals> compiled;
    if (!o->goals.empty()) {
      int frames = o->length > 0 ? o->length : o->seconds > 0 ? int(std::lround(o->seconds * 20)) : 0;
      compiled = std::make_shared<goals::CompiledGoals>(goals::compile_goals(o->goals, frames, g.threads));
      if (o->prompt.empty() && o->prompts.empty()) o->prompt = compiled->spec().prompt;
      o->length = compiled->spec().length;  // the spec's, or the one given (frame keywords resolved against it)
      o->seconds = -1;
    }
#endif
    if (o->prompt.empty() && o->prompts.empty()) throw Error("generate: give --prompt TEXT or --prompts FILE");
    if (o->samples < 1 || o->samples > 1024) throw Error("--num-samples must be in 1..1024");
    std::string info = model::configure_runtime(g.threads);
    if (!g.quiet) std::cerr << info << "\n";
    std::vector<model::GenerateRequest> reqs;
    if (!o->prompts.empty()) reqs = read_prompts(o->prompts);
    else {
      model::GenerateRequest r{o->prompt, o->length};
      if (o->seconds > 0) r.frames = int(std::lround(o->seconds * 20));
      if (r.frames != -1 && (r.frames < 4 || r.frames > 196)) throw Error("length must be 4..196 frames (0.2..9.8 s)");
      reqs.push_back(r);
    }
    std::vector<model::GenerateRequest> all;
    for (const auto& r : reqs)
      for (int s = 0; s < o->samples; ++s) all.push_back(r);
    auto gen = model::Generator::load(o->model.empty() ? shipped_path("models/default") : o->model);
    auto t0 = std::chrono::steady_clock::now();
    std::vector<model::GeneratedMotion> motions;
    std::vector<control::ControlReport> reports;
    if (o->controlled()) {
      if (!o->prompts.empty()) throw Error("generate: --waypoint and --goals take one --prompt (with --num-samples), not --prompts");
      if (all[0].frames < 0) throw Error("generate: controlled generation needs a length: --length, --seconds or the goal spec's length");
      control::ControlSchedule sched = resolve_schedule(c, o->schedule);
      std::vector<control::JointObjective> objectives;
      if (!o->waypoints.empty()) {
        std::vector<control::Waypoint> ws;
        for (const auto& w : o->waypoints) ws.push_back(control::parse_waypoint(w));
        auto t = control::targets_from_waypoints(ws, all[0].frames);
        const int64_t B = int64_t(all.size());
        t.position = t.position.expand({B, -1, -1, -1}).contiguous();
        t.mask = t.mask.expand({B, -1, -1}).contiguous();
        objectives.push_back(control::joint_control_objective(t, o->tolerance));
      }
#ifdef MASKCTL_HAVE_GEOMETRY
      if (compiled)
        for (auto& obj : control::goal_objectives(compiled)) objectives.push_back(std::move(obj));
#endif
      control::ControlledGenerator cg(gen);
      for (auto& m : cg.generate(all, o->gen, sched, objectives)) {
        motions.push_back(std::move(m.motion));
        reports.push_back(std::move(m.report));
      }
    } else {
      motions = gen.generate(all, o->gen);
    }
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json summary = nlohmann::json::array();
    for (size_t i = 0; i < motions.size(); ++i) {
      const auto& m = motions[i];
      for (const auto& w : m.unknown_words) std::cerr << "maskctl: warning: unknown word '" << w << "' in prompt '" << m.prompt << "' (ignored)\n";
      std::string stem = all.size() == 1 ? o->out : o->out + "_" + std::to_string(i);
      nlohmann::json meta{{"prompt", m.prompt}, {"seed", o->gen.seed}, {"tokens", m.tokens}, {"cfg", o->gen.cfg}};
      if (!reports.empty()) meta["control"] = reports[i].to_json();
      auto paths = export_motion(stem, m.joints, meta);
      nlohmann::json row{{"prompt", m.prompt}, {"frames", m.joints.frames}, {"npy", paths.npy.string()}, {"bvh", paths.bvh.string()}};
      if (!reports.empty()) row["control"] = reports[i].to_json();
      summary.push_back(row);
      if (!g.quiet && !o->json) std::cout << paths.npy.string() << ": '" << m.prompt << "', " << m.joints.frames << " frames\n";
      if (!reports.empty() && !o->json) std::cout << "  " << reports[i].one_line() << "\n";
    }
    if (o->json) std::cout << nlohmann::json{{"samples", summary}, {"seconds", secs}}.dump(2) << "\n";
    else if (!g.quiet) std::cout << "generated " << motions.size() << " motion(s) in " << secs << " s\n";
  });
}

}  // namespace maskctl::cli
