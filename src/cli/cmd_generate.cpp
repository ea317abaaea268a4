#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "body_options.hpp"
#include "schedule_options.hpp"
#include "maskctl/core/json_text.hpp"
#include "maskctl/control/controlled_generator.hpp"
#include "maskctl/control/objectives_for.hpp"
#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/data/captions.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/model/runtime.hpp"
#include "maskctl/skeleton/motion_export.hpp"
#ifdef MASKCTL_HAVE_GEOMETRY
#include "maskctl/control/goal_generation.hpp"
#include "maskctl/control/route_objective.hpp"
#include "maskctl/goals/objectives.hpp"
#include "maskctl/render/motion_picture.hpp"
#include "maskctl/render/pose_strip.hpp"
#endif

namespace maskctl::cli {

// `text#length` lines (length in frames, or NA for the model's choice); blank lines and lines that
// start with '#' are skipped.
static std::vector<model::GenerateRequest> read_prompts(const std::string& path, const model::Generator& gen) {
  std::istringstream in(read_text_file(path));
  std::vector<model::GenerateRequest> r;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (!data::is_utf8(line)) throw Error({path, ln}, "prompt is not UTF-8 text (save the file as UTF-8)");
    auto h = line.rfind('#');
    model::GenerateRequest q;
    q.prompt = line.substr(0, h);
    if (h != std::string::npos) {
      std::string len = line.substr(h + 1);
      if (len != "NA") {
        char* end = nullptr;
        long v = std::strtol(len.c_str(), &end, 10);
        if (len.empty() || *end || v < 0 || v > 1'000'000 || !gen.check_frames(int(v)).empty())
          throw Error({path, ln}, "length must be a frame count in " + std::to_string(model::kMinFrames) + ".." +
                                      std::to_string(gen.max_frames()) + " or NA, found '" + len + "'");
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
    bool json = false, picture = false;
    // control
    std::vector<std::string> waypoints;
    std::string goals;
    goals::GoalRequest goal_request;  // --scene, --units, --up-axis, --avoid, --arrive
    std::vector<double> arrive;
    double tolerance = 0.01;
    bool no_body_prior = false, no_plan = false, raw_joints = false;
    std::string foot_lock = "auto";
    control::BodyPriorOptions body;
    goals::RouteOptions route;
    double route_weight = control::ObjectiveRequest{}.route_weight, loop_weight = control::ObjectiveRequest{}.loop_weight, route_band = control::ObjectiveRequest{}.route_band;
    ScheduleOptions schedule;
    bool scene_goals() const {
      return !goals.empty() || !goal_request.scene.empty() || goal_request.quick.avoid || goal_request.quick.physical || !arrive.empty();
    }
    bool controlled() const { return !waypoints.empty() || scene_goals(); }
    double cfg = 0;  // given: gen.cfg; not: the use's (GenerateOptions::cfg)
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("generate", "text -> motion: writes OUT.npy [T,22,3], OUT.bvh and OUT.json per sample");
  auto* p1 = c->add_option("--prompt", o->prompt, "text prompt");
  auto* p2 = c->add_option("--prompts", o->prompts, "file with one text#length per line (#NA: the model chooses)");
  p1->excludes(p2);
  auto* len = c->add_option("--length", o->length, "frames at 20 fps (4..196 with the shipped model); default: the model chooses")
                  ->check(integer_at_least(1));
  c->add_option("--seconds", o->seconds, "length in seconds (alternative to --length)")->check(positive_finite())->excludes(len);
  c->add_option("--seed", o->gen.seed, "random seed")->check(integer_at_least(0))->capture_default_str();
  c->add_option("--num-samples", o->samples, "samples per prompt")->capture_default_str();
  c->add_option("--cfg", o->cfg, "classifier-free guidance scale; default 3 for text alone, 4 under goals (each chosen on val: models/default/README.md)");
  c->add_option("--cfg-residual", o->gen.cfg_residual, "CFG scale of the residual layers")->capture_default_str();
  c->add_option("--temperature", o->gen.temperature, "sampling temperature")->capture_default_str();
  c->add_option("--topk-ratio", o->gen.topk_ratio, "top-k filter ratio (0.9 keeps 10% of codes)")->capture_default_str();
  c->add_option("--steps", o->gen.steps, "MaskGIT unmasking steps")->capture_default_str();
  c->add_option("--out", o->out, "output stem (index appended for several samples)")->capture_default_str();
  c->add_option("--model", o->model, "model folder with tokenizer.ckpt, t2m.ckpt, residual.ckpt");
  c->add_flag("--json", o->json, "print a JSON summary");
#ifdef MASKCTL_HAVE_GEOMETRY
  c->add_flag("--picture", o->picture, "also draw each sample as OUT.png (maskctl render): the scene, goals, planned route and violations; and its poses as OUT_poses.png");
#endif
  c->add_option("--waypoint", o->waypoints, "joint target JOINT:FRAME:X,Y,Z (SMPL name or index, frame at 20 fps, metres; repeatable)");
#ifdef MASKCTL_HAVE_GEOMETRY
  c->add_option("--goals", o->goals, "goal spec YAML (docs/goals.md); its scene, prompt and length are used unless given here");
  c->add_option("--scene", o->goal_request.scene, "scene YAML or a bare mesh (.obj/.ply/.off/.stl; a floor is added under it); replaces the spec's scene");
  c->add_option("--units", o->goal_request.units, "units of a bare --scene mesh: m, cm, mm or in")->capture_default_str();
  c->add_option("--up-axis", o->goal_request.up_axis, "up axis of a bare --scene mesh: y or z")->capture_default_str();
  c->add_flag("--avoid", o->goal_request.quick.avoid, "add a goal: the whole body clear of the scene on every frame");
  c->add_flag("--physical", o->goal_request.quick.physical, "add goals: feet that do not skate and no self-collision, every frame");
  c->add_option("--avoid-margin", o->goal_request.quick.avoid_margin, "clearance of --avoid (m)")->capture_default_str();
  c->add_option("--arrive", o->arrive, "add a goal: the pelvis at X,Z (m) on the last frame")->delimiter(',')->expected(2);
  c->add_option("--arrive-tolerance", o->goal_request.quick.arrive_tolerance, "tolerance of --arrive (m)")->capture_default_str();
#endif
  c->add_option("--tolerance", o->tolerance, "waypoint tolerance in metres")->capture_default_str();
  c->add_flag("--raw-joints", o->raw_joints, "write the network's joints, not their fit to a fixed skeleton (bones then change length, and the BVH differs from the npy)");
  c->add_option("--foot-lock", o->foot_lock,
                "lock planted feet in the skeleton fit (skeleton/foot_lock.hpp): auto = on without goals; under goals, kept where every "
                "goal and a plausible body still hold; off = never")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  c->add_flag("--no-body-prior", o->no_body_prior, "optimise the goals alone, without the bone-length and acceleration priors");
  c->add_flag("--no-plan", o->no_plan, "do not plan a pelvis route (round the scene, or a loop in a region with no scene) before optimising");
  c->add_option("--route-weight", o->route_weight, "weight of following the planned route")->capture_default_str();
  add_route_options(c, o->route);
  c->add_option("--loop-weight", o->loop_weight, "the route's weight where it is a loop in a region with no scene")->capture_default_str();
  c->add_option("--route-band", o->route_band, "metres the pelvis may stray from the route for free")->capture_default_str();
  add_body_options(c, o->body);
  add_schedule_options(c, o->schedule);
  c->callback([o, &g, c] {
#ifdef MASKCTL_HAVE_GEOMETRY
    std::shared_ptr<goals::CompiledGoals> compiled;
    if (o->scene_goals()) {
      auto& r = o->goal_request;
      r.spec = o->goals;
      r.prompt = o->prompt;
      r.length = o->length > 0 ? o->length : o->seconds > 0 ? int(std::lround(o->seconds * kMotionFps)) : 0;
      if (!o->arrive.empty()) r.quick.arrive = true, r.quick.arrive_xz = {o->arrive[0], o->arrive[1]};
      r.threads = g.threads;
      compiled = std::make_shared<goals::CompiledGoals>(goals::compile_goal_request(r));
      if (o->prompt.empty() && o->prompts.empty()) o->prompt = compiled->spec().prompt;
      o->length = compiled->spec().length;  // the spec's, or the one given (frame keywords resolved against it)
      o->seconds = -1;
    }
#endif
    if (o->prompt.empty() && o->prompts.empty()) throw Error("generate: give --prompt TEXT or --prompts FILE");
    if (!data::is_utf8(o->prompt)) throw Error("generate: the prompt is not UTF-8 text");
    if (o->samples < 1 || o->samples > 1024) throw Error("--num-samples must be in 1..1024");
    o->gen.fit_skeleton = !o->raw_joints;
    o->gen.fit.foot_lock.enabled = o->foot_lock == "on" || (o->foot_lock == "auto" && !o->controlled());
    if (c->count("--cfg") > 0) o->gen.cfg = o->cfg;
    o->gen.fit.threads = g.threads;
    std::string info = model::configure_runtime(g.threads);
    if (!g.quiet) std::cerr << info << "\n";
    auto gen = model::Generator::load(o->model.empty() ? shipped_path("models/default") : o->model);
    std::vector<model::GenerateRequest> reqs;
    if (!o->prompts.empty()) reqs = read_prompts(o->prompts, gen);
    else {
      model::GenerateRequest r{o->prompt, o->length};
      if (o->seconds > 0) r.frames = int(std::lround(o->seconds * kMotionFps));
      if (r.frames != -1)
        if (auto why = gen.check_frames(r.frames); !why.empty()) throw Error("generate: " + why);
      reqs.push_back(r);
    }
    std::vector<model::GenerateRequest> all;
    for (const auto& r : reqs)
      for (int s = 0; s < o->samples; ++s) all.push_back(r);
    auto t0 = std::chrono::steady_clock::now();
    std::vector<model::GeneratedMotion> motions;
    std::vector<control::ControlReport> reports;
#ifdef MASKCTL_HAVE_GEOMETRY
    std::vector<goals::RoutePlan> plans;
#endif
    if (o->controlled()) {
      if (!o->prompts.empty()) throw Error("generate: --waypoint and --goals take one --prompt (with --num-samples), not --prompts");
      if (all[0].frames < 0) throw Error("generate: controlled generation needs a length: --length, --seconds or the goal spec's length");
      control::ControlSchedule sched = resolve_schedule(c, o->schedule);
      if (o->foot_lock == "off") sched.lock_feet_where_goals_hold = false;
      control::ObjectiveRequest oq;
      for (const auto& w : o->waypoints) oq.waypoints.push_back(control::parse_waypoint(w));
      oq.waypoint_tolerance = o->tolerance;
      oq.body = o->body;
      oq.body.enabled = !o->no_body_prior;
      oq.route_weight = o->route_weight;
      oq.loop_weight = o->loop_weight;
      oq.route_band = o->route_band;
      std::vector<control::ControlledMotion> controlled;
#ifdef MASKCTL_HAVE_GEOMETRY
      oq.goals = compiled;
      auto run = control::generate_under_goals(gen, all, o->gen, sched, oq, !o->no_plan, o->route);
      plans = std::move(run.plans);
      for (const auto& p : plans)
        if (!p.found) std::cerr << "maskctl: " << p.why << "; optimising the goals without a route\n";
      controlled = std::move(run.controlled);
#else
      controlled = control::generate_under_request(gen, all, o->gen, sched, oq);
#endif
      for (auto& m : controlled) {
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
      for (const auto& w : m.mapped_words)
        if (w.known.empty())
          std::cerr << "maskctl: '" << w.word << "' is a " << w.how << " before its noun: dropped, the noun says what is done\n";
        else
          std::cerr << "maskctl: '" << w.word << "' is not in the captions' words: read as '" << w.known << "' (WordNet " << w.how << ")\n";
      for (const auto& w : m.unknown_words) std::cerr << "maskctl: warning: unknown word '" << w << "' in prompt '" << m.prompt << "' (ignored)\n";
      if (!m.follows_text)
        std::cerr << "maskctl: warning: prompt '" << m.prompt << "' has no word the model knows: the motion follows no text\n";
      std::string stem = all.size() == 1 ? o->out : o->out + "_" + std::to_string(i);
      nlohmann::json meta{{"prompt", m.prompt}, {"seed", o->gen.seed}, {"tokens", m.tokens}, {"cfg", o->gen.cfg_or(o->controlled() ? model::kCfgUnderGoals : model::kCfgTextAlone)}};
      nlohmann::json mapped = nlohmann::json::array();
      for (const auto& w : m.mapped_words) mapped.push_back({{"word", w.word}, {"read_as", w.known}, {"how", w.how}});
      meta["mapped_words"] = mapped;
      meta["unknown_words"] = m.unknown_words;
      meta["follows_text"] = m.follows_text;
      if (!reports.empty()) meta["control"] = reports[i].to_json();
#ifdef MASKCTL_HAVE_GEOMETRY
      if (i < plans.size()) meta["control"]["route"] = control::route_json(plans[i]);
#endif
      auto paths = export_motion(stem, m.joints, meta, m.fit ? &*m.fit : nullptr);
      nlohmann::json row{{"prompt", m.prompt}, {"frames", m.joints.frames}, {"npy", paths.npy.string()}, {"bvh", paths.bvh.string()}};
      if (m.fit) row["skeleton_fit"] = {{"mean_residual_m", m.fit->mean_residual_m}, {"max_residual_m", m.fit->max_residual_m}};
      if (!reports.empty()) row["control"] = reports[i].to_json();
#ifdef MASKCTL_HAVE_GEOMETRY
      if (o->picture) {
        render::MotionPicture pic;
        pic.motion = &m.joints;
        pic.spec = compiled ? &compiled->spec() : nullptr;
        pic.scene = compiled ? compiled->scene() : nullptr;
        if (i < plans.size() && plans[i].found) pic.route = plans[i].pelvis;
        pic.title = "'" + m.prompt + "'" + (reports.empty() ? "" : reports[i].all_met ? ", all goals met" : ", NOT all goals met");
        const std::filesystem::path png = stem + ".png";
        render::render_motion_picture(pic, png);
        row["picture"] = png.string();
        render::PoseStrip strip;
        strip.rows = {{&m.joints, "motion", render::PoseView::kSide}, {&m.joints, "motion", render::PoseView::kFront}};
        strip.title = "'" + m.prompt + "': poses";
        const std::filesystem::path poses = stem + "_poses.png";
        render::render_pose_strip(strip, poses);
        row["poses_picture"] = poses.string();
      }
#endif
      summary.push_back(row);
      if (!g.quiet && !o->json) std::cout << paths.npy.string() << ": '" << m.prompt << "', " << m.joints.frames << " frames\n";
      if (!reports.empty() && !o->json) std::cout << "  " << reports[i].one_line() << "\n";
      if (row.contains("picture") && !g.quiet && !o->json)
        std::cout << "  picture: " << row["picture"].get<std::string>() << ", poses: " << row["poses_picture"].get<std::string>() << "\n";
    }
    if (o->json) std::cout << json_text(nlohmann::json{{"samples", summary}, {"seconds", secs}}) << "\n";
    else if (!g.quiet) std::cout << "generated " << motions.size() << " motion(s) in " << secs << " s\n";
  });
}

}  // namespace maskctl::cli
