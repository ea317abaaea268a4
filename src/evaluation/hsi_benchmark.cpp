#include "maskctl/evaluation/hsi_benchmark.hpp"

#include <algorithm>
#include <tuple>
#include <cctype>
#include <chrono>
#include <cmath>
#include <functional>
#include <iomanip>
#include <random>
#include <memory>
#include <sstream>

#include "maskctl/control/goal_generation.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/parallel_for.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/eval/text_motion_metrics.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/goals/objectives.hpp"
#include "maskctl/model/runtime.hpp"
#include "maskctl/render/motion_picture.hpp"
#include "maskctl/render/pose_strip.hpp"
#include "maskctl/skeleton/self_collision.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::evaluation {

std::string HsiOptions::Validate() const {
  if (samples < 1 || samples > 100000) return "samples per task must be in 1..100000";
  if (workers < 0) return "workers must be >= 0 (0: one per core)";
  if (!(acceleration_limit > 0) || !(pelvis_vertical_speed_limit > 0) || !(bone_slack >= 0) || !(fit_slack >= 0))
    return "acceleration and pelvis vertical speed limits > 0, bone slack and fit slack >= 0 expected";
  for (const auto& t : tasks)
    if (t != "hsi1" && t != "hsi2" && t != "hsi2_literal" && t != "hsi3" && t != "scenes")
      return "unknown task '" + t + "' (hsi1, hsi2, hsi2_literal, hsi3, scenes)";
  return schedule.Validate();
}

namespace {

using goals::Compare;
using goals::Goal;
using goals::GoalType;

double y_of(const JointPositions& j, int t, int k) { return j.at(t, k)[1]; }

Goal height_goal(const std::string& name, int joint, std::vector<int> frames, Compare op, double value, double tolerance) {
  Goal g;
  g.type = GoalType::kJointHeight;
  g.name = name;
  g.joints = {joint};
  g.frames = std::move(frames);
  g.op = op;
  g.value = value;
  g.tolerance = tolerance;
  return g;
}

// One sample's task: the goals (compiled for its length) and the protocol's error on joints.
struct SampleTask {
  std::shared_ptr<const goals::CompiledGoals> goals;
  std::function<double(const JointPositions&)> error;
  std::function<bool(const JointPositions&)> failed;  // beyond the goals' own pass (HSI-1's 5 cm rule)
};

std::shared_ptr<const goals::CompiledGoals> in_memory(int frames, std::vector<Goal> gs, const std::string& name) {
  goals::GoalSpec s;
  s.file = "<" + name + ">";
  s.length = frames;
  s.goals = std::move(gs);
  return std::make_shared<goals::CompiledGoals>(std::move(s), nullptr);
}

SampleTask hsi1(const HeadTargets& h) {
  const int L = h.prompt.frames;
  const std::array<int, 3> f{0, L / 2, L - 1};
  std::vector<Goal> gs;
  for (int i = 0; i < 3; ++i) gs.push_back(height_goal("head_" + std::to_string(f[size_t(i)]), smpl22::kHead, {f[size_t(i)]}, Compare::kEqual, h.heights[size_t(i)], 0.05));
  SampleTask t{in_memory(L, gs, "hsi1"), {}, {}};
  t.error = [h, f](const JointPositions& j) {
    double e = 0;
    for (int i = 0; i < 3; ++i) e += std::abs(y_of(j, f[size_t(i)], smpl22::kHead) - h.heights[size_t(i)]);
    return e / 3;
  };
  t.failed = [h, f](const JointPositions& j) {
    for (int i = 0; i < 3; ++i)
      if (std::abs(y_of(j, f[size_t(i)], smpl22::kHead) - h.heights[size_t(i)]) >= 0.05) return true;
    return false;
  };
  return t;
}

// HSI-2 with head bounds `high` at the ends and `low` at the middle frame.
SampleTask hsi2(int L, double high, double low) {
  std::vector<Goal> gs{height_goal("head_high_at_ends", smpl22::kHead, {0, L - 1}, Compare::kGreaterEqual, high, 0.0),
                       height_goal("head_low_in_middle", smpl22::kHead, {L / 2}, Compare::kLessEqual, low, 0.0)};
  Goal feet;
  feet.type = GoalType::kGroundContact;
  feet.name = "feet_above_floor";
  feet.joints = {smpl22::kLeftFoot, smpl22::kRightFoot};
  feet.frames = {L / 2};
  feet.tolerance = 0.0;
  gs.push_back(feet);
  SampleTask t{in_memory(L, gs, "hsi2"), {}, {}};
  t.error = [L, high, low](const JointPositions& j) {
    const double head = (std::max(0.0, high - y_of(j, 0, smpl22::kHead)) + std::max(0.0, high - y_of(j, L - 1, smpl22::kHead)) +
                         std::max(0.0, y_of(j, L / 2, smpl22::kHead) - low)) / 3;
    const double feet = (std::max(0.0, -y_of(j, L / 2, smpl22::kLeftFoot)) + std::max(0.0, -y_of(j, L / 2, smpl22::kRightFoot))) / 2;
    return (head + feet) / 2;
  };
  return t;
}

SampleTask hsi3(int L) {
  Goal g;
  g.type = GoalType::kRegionBox;
  g.name = "stay_in_square";
  for (int k = 0; k < smpl22::kJoints; ++k) g.joints.push_back(k);
  for (int f = 0; f < L; ++f) g.frames.push_back(f);
  g.box_min = {-1, -std::numeric_limits<double>::infinity(), -1};
  g.box_max = {1, std::numeric_limits<double>::infinity(), 1};
  g.tolerance = 0.0;
  SampleTask t{in_memory(L, {g}, "hsi3"), {}, {}};
  t.error = [](const JointPositions& j) {
    double e = 0;
    for (int f = 0; f < j.frames; ++f)
      for (int k = 0; k < j.joints; ++k) {
        const float* p = j.at(f, k);
        e += std::max(0.0, p[0] - 1.0) + std::max(0.0, -1.0 - p[0]) + std::max(0.0, p[2] - 1.0) + std::max(0.0, -1.0 - p[2]);
      }
    return e / (4.0 * j.frames * j.joints);
  };
  return t;
}

torch::Tensor as_batch(const JointPositions& j) { return features::joints_to_tensor(j).unsqueeze(0); }

struct Accumulator {
  HsiTaskResult r;
  std::vector<JointPositions> made, plain;  // for HsiQuality
  std::vector<std::string> texts;
  double seconds = 0, passes = 0, error = 0, skate = 0, skate_plain = 0, fit_mean = 0, fit_mean_plain = 0;
  int goal_failed = 0, failed = 0, implausible = 0, implausible_plain = 0, routed = 0;
  void finish() {
    const double n = std::max(1, r.samples);
    r.constraint_error = error / n;
    r.failure_rate = failed / n;
    r.goal_failure_rate = goal_failed / n;
    r.implausible_rate = implausible / n;
    r.implausible_rate_unconstrained = implausible_plain / n;
    r.foot_skate = skate / n;
    r.foot_skate_unconstrained = skate_plain / n;
    r.seconds_per_sample = seconds / n;
    r.decoder_passes = passes / n;
    r.routes_planned = routed / n;
    r.fit_residual_mean = fit_mean / n;
    r.fit_residual_mean_unconstrained = fit_mean_plain / n;
  }
};

// Evaluator embeddings of controlled motions, their unconstrained ones and their prompts.
struct Embedded {
  std::vector<std::vector<double>> made, plain, text;
  void append(const Embedded& o) {
    made.insert(made.end(), o.made.begin(), o.made.end());
    plain.insert(plain.end(), o.plain.begin(), o.plain.end());
    text.insert(text.end(), o.text.begin(), o.text.end());
  }
};

Embedded embed_all(model::LoadedEvaluator& ev, const std::vector<JointPositions>& made, const std::vector<JointPositions>& plain,
                   const std::vector<std::string>& texts) {
  return {ev.embed_motions(made), ev.embed_motions(plain), ev.embed_captions(texts)};
}

void measure_quality(const Embedded& e, const std::vector<std::vector<double>>& truth, double& mm, double& mm_plain, double& fid,
                     double& fid_plain) {
  if (e.made.empty()) return;
  const LearntScores made = score_embeddings(e.made, e.text, truth), plain = score_embeddings(e.plain, e.text, truth);
  mm = made.mm_dist, mm_plain = plain.mm_dist, fid = made.fid, fid_plain = plain.fid;
}

}  // namespace

// The first sample of a task as pictures a person can judge: PREFIX_<task, lower case, _>.png (the
// goals) and PREFIX_<task>_poses.png (the body, controlled and unconstrained).
static std::pair<std::string, std::string> draw_sample(const std::string& prefix, const std::string& task, const goals::CompiledGoals& goals,
                                                       const JointPositions& j, const JointPositions& plain, const control::GoalGeneration& run) {
  std::string slug;
  for (char c : task) slug += std::isalnum(static_cast<unsigned char>(c)) ? char(std::tolower(static_cast<unsigned char>(c))) : '_';
  render::MotionPicture pic;
  pic.motion = &j;
  pic.spec = &goals.spec();
  pic.scene = goals.scene();
  if (!run.plans.empty() && run.plans[0].found) pic.route = run.plans[0].pelvis;
  pic.title = task + ": '" + run.controlled[0].motion.prompt + "', " + (run.controlled[0].report.all_met ? "all goals met" : "NOT all goals met");
  const std::string path = prefix + "_" + slug + ".png";
  render::render_motion_picture(pic, path);
  render::PoseStrip strip;
  strip.rows = {{&j, "controlled", render::PoseView::kSide}, {&j, "controlled", render::PoseView::kFront}, {&plain, "unconstrained", render::PoseView::kSide}};
  strip.title = task + ": '" + run.controlled[0].motion.prompt + "': poses, controlled and unconstrained";
  strip.row_height = 240;
  const std::string poses = prefix + "_" + slug + "_poses.png";
  render::render_pose_strip(strip, poses);
  return {path, poses};
}

HsiResult run_hsi_benchmark(model::Generator& gen, const std::vector<HsiPrompt>& prompts, const std::vector<HeadTargets>& head,
                            const HsiOptions& opt) {
  if (auto why = opt.Validate(); !why.empty()) throw Error("eval hsi: " + why);
  if (prompts.empty()) throw Error("eval hsi: no walking or running prompts");
  auto wanted = [&](const char* t) { return opt.tasks.empty() || std::find(opt.tasks.begin(), opt.tasks.end(), t) != opt.tasks.end(); };
  HsiResult out;
  // name, protocol, builder of sample i's task from its prompt and its unconstrained motion.
  struct Task {
    std::string name, protocol;
    std::function<std::pair<HsiPrompt, SampleTask>(int i, const std::function<JointPositions(const HsiPrompt&)>& plain)> make;
  };
  std::vector<Task> tasks;
  if (wanted("hsi1")) {
    if (head.empty()) {
      HsiTaskResult skipped;
      skipped.name = "HSI-1 head height";
      skipped.notes.push_back("skipped: no held-out clips (give --data to take head heights from the test split)");
      out.tasks.push_back(skipped);
    } else {
      tasks.push_back({"HSI-1 head height", "head y at frames 0, L/2, L-1 = a held-out clip's (its caption and length); error: mean |dy|; fails when any >= 0.05 m",
                       [&](int i, const auto&) {
                         const auto& h = head[size_t(i) % head.size()];
                         return std::make_pair(h.prompt, hsi1(h));
                       }});
    }
  }
  if (wanted("hsi2"))
    tasks.push_back({"HSI-2 overhead barrier (relative)", "head >= h - 0.05 at the ends, <= h/3 at L/2, feet >= 0 at L/2; h: the unconstrained motion's median head height (METHOD.md 6.4 on this data)",
                     [&](int i, const auto& plain) {
                       const HsiPrompt& p = prompts[size_t(i) % prompts.size()];
                       JointPositions j = plain(p);
                       std::vector<float> hy;
                       for (int f = 0; f < j.frames; ++f) hy.push_back(j.at(f, smpl22::kHead)[1]);
                       std::nth_element(hy.begin(), hy.begin() + std::ptrdiff_t(hy.size() / 2), hy.end());
                       const double h = hy[hy.size() / 2];
                       return std::make_pair(p, hsi2(p.frames, h - 0.05, h / 3));
                     }});
  if (wanted("hsi2_literal"))
    tasks.push_back({"HSI-2 overhead barrier (literal)", "head >= 1.5 m at the ends, <= 0.5 m at L/2, feet >= 0 at L/2 (HumanML3D's thresholds; this data's head stands at ~1.36 m)",
                     [&](int i, const auto&) {
                       const HsiPrompt& p = prompts[size_t(i) % prompts.size()];
                       return std::make_pair(p, hsi2(p.frames, 1.5, 0.5));
                     }});
  if (wanted("hsi3"))
    tasks.push_back({"HSI-3 limited space", "all joints, all frames inside |x| <= 1, |z| <= 1; error: mean of the four hinges / 4",
                     [&](int i, const auto&) {
                       const HsiPrompt& p = prompts[size_t(i) % prompts.size()];
                       return std::make_pair(p, hsi3(p.frames));
                     }});
  if (wanted("scenes"))
    for (const auto& spec : opt.scene_specs) {
      auto compiled = std::make_shared<const goals::CompiledGoals>(goals::compile_goals(spec));
      tasks.push_back({(compiled->scene() ? "scene " : "goals ") + spec.stem().string(), "every goal of " + spec.filename().string() + " (its prompt and length); error: mean of the goals' errors",
                       [compiled](int, const auto&) {
                         SampleTask t{compiled, {}, {}};
                         t.error = [compiled](const JointPositions& j) {
                           double e = 0;
                           auto ev = compiled->evaluate(as_batch(j));
                           for (const auto& g : ev) e += g.error.item<double>();
                           return ev.empty() ? 0.0 : e / double(ev.size());
                         };
                         return std::make_pair(HsiPrompt{compiled->spec().prompt, compiled->spec().length}, t);
                       }});
    }
  Embedded pooled;
  Progress bar("eval hsi", int64_t(tasks.size()) * opt.samples, opt.progress);
  // Samples are independent (each its own seed and generator), so `workers` of them run at once.
  // Each runs on one thread, whatever --threads says: one sample's small ops gain little from a
  // second (the decoder pass 1.09x, bench/results/model.md), two samples side by side use both
  // cores (1.9-2.0x, bench/results/hsi_workers.md), and the rounding, so every figure, stays the same.
  // Each outcome lands in its own slot and is accumulated in sample order.
  const int workers = std::max(1, std::min(thread_count(opt.workers), opt.samples));
  struct Outcome {
    HsiTaskResult::Sample row;  // its prompt, verdicts and acceleration are read from here
    JointPositions made, plain;
    control::GoalGeneration run;  // for the first sample's picture
    std::shared_ptr<const goals::CompiledGoals> goals;
    bool implausible_plain = false, routed = false, fitted = false;
    double bone = 0, bone_plain = 0, a_plain = 0, v_plain = 0, penetration_cm = 0;
  };
  for (const auto& task : tasks) {
    Accumulator acc;
    acc.r.name = task.name;
    acc.r.protocol = task.protocol;
    std::vector<Outcome> outcomes(static_cast<size_t>(opt.samples));
    const auto task_start = std::chrono::steady_clock::now();
    parallel_for(opt.samples, workers, [&](int i) {
      Outcome& o = outcomes[size_t(i)];
      model::GenerateOptions go;
      go.seed = opt.seed + opt.seed_offset + uint64_t(i);
      go.cfg = opt.cfg;
      go.fit.foot_lock.enabled = opt.foot_lock;
      go.fit.threads = 1;
      // The unconstrained motion, made once: the task may read it, the priors hold to it, and it
      // is the plausibility baseline.
      auto t0 = std::chrono::steady_clock::now();  // a sample's time includes its unconstrained motion
      std::vector<model::GeneratedMotion> plain_motion;
      HsiPrompt used;
      auto plain = [&](const HsiPrompt& p) {
        used = p;
        plain_motion = gen.generate({{p.text, p.frames}}, go);
        return plain_motion[0].joints;
      };
      auto [prompt, sample] = task.make(i, plain);
      if (plain_motion.empty() || used.text != prompt.text || used.frames != prompt.frames) plain(prompt);
      const JointPositions& plain_joints = plain_motion[0].joints;
      control::ObjectiveRequest q;
      q.goals = sample.goals;
      q.body = opt.body;
      q.route_weight = opt.route_weight;
      q.loop_weight = opt.loop_weight;
      auto run = control::generate_under_goals(gen, {{prompt.text, prompt.frames}}, go, opt.schedule, q, true, opt.route, &plain_motion);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto& m = run.controlled[0];
      const JointPositions& j = m.motion.joints;
      o.routed = !run.plans.empty() && run.plans[0].found;
      const bool goal_failed = !m.report.all_met || (sample.failed && sample.failed(j));
      auto ev = sample.goals->evaluate(as_batch(j));
      for (size_t g = 0; g < ev.size(); ++g) {
        const auto type = sample.goals->spec().goals[g].type;
        if (type == GoalType::kObstacle || type == GoalType::kUnderCeiling) o.penetration_cm = std::max(o.penetration_cm, 100 * ev[g].worst.item<double>());
      }
      const double bone = eval::max_bone_length_change(j), bone_plain = eval::max_bone_length_change(plain_joints);
      const double a = eval::max_acceleration(j), a_plain = eval::max_acceleration(plain_joints);
      const bool fitted = m.motion.fit && plain_motion[0].fit;
      const double fit_max = fitted ? m.motion.fit->max_residual_m : 0, fit_plain = fitted ? plain_motion[0].fit->max_residual_m : 0;
      const double v = eval::max_vertical_speed(j, smpl22::kPelvis), v_plain = eval::max_vertical_speed(plain_joints, smpl22::kPelvis);
      const bool implausible = a > opt.acceleration_limit || v > opt.pelvis_vertical_speed_limit || (fitted ? fit_max > fit_plain + opt.fit_slack : bone > bone_plain + opt.bone_slack);
      const double error = sample.error(j);
      std::ostringstream why;
      why.precision(3);
      for (const auto& r : m.report.objectives)
        if (!r.regulariser && !r.met) why << (why.tellp() > 0 ? ", " : "goals failed: ") << r.name << " (worst " << r.worst << ")";
      if (sample.failed && sample.failed(j)) why << (why.tellp() > 0 ? "; " : "") << "the protocol's failure rule";
      if (a > opt.acceleration_limit) why << (why.tellp() > 0 ? "; " : "") << "acceleration " << a << " > " << opt.acceleration_limit << " m/frame^2";
      if (v > opt.pelvis_vertical_speed_limit)
        why << (why.tellp() > 0 ? "; " : "") << "pelvis vertical speed " << v << " > " << opt.pelvis_vertical_speed_limit << " m/frame";
      if (fitted && fit_max > fit_plain + opt.fit_slack)
        why << (why.tellp() > 0 ? "; " : "") << "fit residual " << 100 * fit_max << " cm > " << 100 * fit_plain << " + " << 100 * opt.fit_slack << " cm";
      if (!fitted && bone > bone_plain + opt.bone_slack)
        why << (why.tellp() > 0 ? "; " : "") << "bone-length change " << bone << " > " << bone_plain << " + " << opt.bone_slack;
      o.row = {go.seed, prompt.text, goal_failed, implausible, error, fit_max, fit_plain, a,
               eval::foot_skating_ratio(j), eval::foot_skating_ratio(plain_joints), seconds, double(m.report.decoder_passes)};
      o.row.why = why.str();
      o.row.pelvis_vertical_speed = v;
      o.row.skeleton_fits = m.report.skeleton_fits;
      o.row.seconds_fit = m.report.seconds_fit;
      if (fitted) {
        auto worst_at = [](const auto& f) { return std::string(smpl22::kNames[size_t(f.worst_joint)]) + "@" + std::to_string(f.worst_frame); };
        o.row.fit_residual_mean = m.motion.fit->mean_residual_m;
        o.row.fit_residual_mean_unconstrained = plain_motion[0].fit->mean_residual_m;
        o.row.fit_worst = worst_at(*m.motion.fit);
        o.row.fit_worst_unconstrained = worst_at(*plain_motion[0].fit);
      }
      o.made = j;
      o.plain = plain_joints;
      o.goals = sample.goals;
      o.implausible_plain = a_plain > opt.acceleration_limit || v_plain > opt.pelvis_vertical_speed_limit;
      o.v_plain = v_plain;
      o.fitted = fitted;
      o.bone = bone, o.bone_plain = bone_plain, o.a_plain = a_plain;
      if (i == 0) o.run = std::move(run);
      bar.advance(1, task.name);
    }, [] { return model::ScopedThreadCap(1); });
    acc.r.wall_seconds_per_sample = std::chrono::duration<double>(std::chrono::steady_clock::now() - task_start).count() / std::max(1, opt.samples);
    acc.r.workers = workers;
    for (int i = 0; i < opt.samples; ++i) {
      const Outcome& o = outcomes[size_t(i)];
      acc.seconds += o.row.seconds;
      acc.passes += o.row.decoder_passes;
      acc.routed += o.routed ? 1 : 0;
      acc.r.deepest_penetration_cm = std::max(acc.r.deepest_penetration_cm, o.penetration_cm);
      if (o.fitted) {
        acc.r.fit_residual_max = std::max(acc.r.fit_residual_max, o.row.fit_residual_max);
        acc.r.fit_residual_max_unconstrained = std::max(acc.r.fit_residual_max_unconstrained, o.row.fit_residual_max_unconstrained);
        acc.fit_mean += o.row.fit_residual_mean;
        acc.fit_mean_plain += o.row.fit_residual_mean_unconstrained;
      }
      acc.r.per_sample.push_back(o.row);
      acc.error += o.row.error;
      acc.goal_failed += o.row.goal_failed ? 1 : 0;
      acc.failed += o.row.goal_failed || o.row.implausible ? 1 : 0;
      acc.implausible += o.row.implausible ? 1 : 0;
      acc.implausible_plain += o.implausible_plain ? 1 : 0;
      acc.r.bone_change = std::max(acc.r.bone_change, o.bone);
      acc.r.bone_change_unconstrained = std::max(acc.r.bone_change_unconstrained, o.bone_plain);
      acc.r.max_acceleration = std::max(acc.r.max_acceleration, o.row.max_acceleration);
      acc.r.max_acceleration_unconstrained = std::max(acc.r.max_acceleration_unconstrained, o.a_plain);
      acc.r.pelvis_vertical_speed = std::max(acc.r.pelvis_vertical_speed, o.row.pelvis_vertical_speed);
      acc.r.pelvis_vertical_speed_unconstrained = std::max(acc.r.pelvis_vertical_speed_unconstrained, o.v_plain);
      acc.r.self_penetration_cm = std::max(acc.r.self_penetration_cm, 100 * skeleton::max_self_penetration(o.made));
      acc.r.self_penetration_unconstrained_cm = std::max(acc.r.self_penetration_unconstrained_cm, 100 * skeleton::max_self_penetration(o.plain));
      acc.skate += o.row.foot_skate;
      acc.skate_plain += o.row.foot_skate_unconstrained;
      if (opt.quality.evaluator) acc.made.push_back(o.made), acc.plain.push_back(o.plain), acc.texts.push_back(o.row.prompt);
      if (i == 0 && !opt.picture_prefix.empty())
        std::tie(acc.r.picture, acc.r.poses_picture) = draw_sample(opt.picture_prefix, task.name, *o.goals, o.made, o.plain, o.run);
      ++acc.r.samples;
    }
    acc.finish();
    if (opt.quality.evaluator) {
      Embedded e = embed_all(*opt.quality.evaluator, acc.made, acc.plain, acc.texts);
      measure_quality(e, opt.quality.ground_truth, acc.r.mm_dist, acc.r.mm_dist_unconstrained, acc.r.fid, acc.r.fid_unconstrained);
      pooled.append(e);
    }
    out.tasks.push_back(acc.r);
  }
  bar.finish();
  if (opt.quality.evaluator) {
    out.pooled_samples = int(pooled.made.size());
    measure_quality(pooled, opt.quality.ground_truth, out.mm_dist, out.mm_dist_unconstrained, out.fid, out.fid_unconstrained);
  }
  return out;
}

nlohmann::json HsiTaskResult::to_json() const {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& s : per_sample)
    rows.push_back({{"seed", s.seed}, {"prompt", s.prompt}, {"goal_failed", s.goal_failed}, {"implausible", s.implausible},
                    {"constraint_error_m", s.error}, {"fit_residual_max_m", s.fit_residual_max},
                    {"fit_residual_max_unconstrained_m", s.fit_residual_max_unconstrained}, {"max_acceleration", s.max_acceleration},
                    {"pelvis_vertical_speed", s.pelvis_vertical_speed},
                    {"foot_skate", s.foot_skate}, {"foot_skate_unconstrained", s.foot_skate_unconstrained}, {"seconds", s.seconds},
                    {"decoder_passes", s.decoder_passes}, {"skeleton_fits", s.skeleton_fits}, {"seconds_fit", s.seconds_fit},
                    {"fit_residual_mean_m", s.fit_residual_mean},
                    {"fit_residual_mean_unconstrained_m", s.fit_residual_mean_unconstrained}, {"fit_worst", s.fit_worst},
                    {"fit_worst_unconstrained", s.fit_worst_unconstrained}, {"why", s.why}});
  return {{"task", name},
          {"protocol", protocol},
          {"samples", samples},
          {"constraint_error_m", constraint_error},
          {"failure_rate", failure_rate},
          {"goal_failure_rate", goal_failure_rate},
          {"implausible_rate", implausible_rate},
          {"implausible_rate_unconstrained", implausible_rate_unconstrained},
          {"deepest_penetration_cm", deepest_penetration_cm},
          {"bone_length_change_max", bone_change},
          {"bone_length_change_max_unconstrained", bone_change_unconstrained},
          {"fit_residual_max_m", fit_residual_max},
          {"fit_residual_max_unconstrained_m", fit_residual_max_unconstrained},
          {"fit_residual_mean_m", fit_residual_mean},
          {"fit_residual_mean_unconstrained_m", fit_residual_mean_unconstrained},
          {"max_acceleration", max_acceleration},
          {"max_acceleration_unconstrained", max_acceleration_unconstrained},
          {"pelvis_vertical_speed", pelvis_vertical_speed},
          {"pelvis_vertical_speed_unconstrained", pelvis_vertical_speed_unconstrained},
          {"foot_skate", foot_skate},
          {"foot_skate_unconstrained", foot_skate_unconstrained},
          {"self_penetration_cm", self_penetration_cm},
          {"self_penetration_unconstrained_cm", self_penetration_unconstrained_cm},
          {"seconds_per_sample", seconds_per_sample},
          {"wall_seconds_per_sample", wall_seconds_per_sample},
          {"workers", workers},
          {"decoder_passes_per_sample", decoder_passes},
          {"routes_planned", routes_planned},
          {"picture", picture},
          {"poses_picture", poses_picture},
          {"notes", notes},
          {"mm_dist", mm_dist},
          {"mm_dist_unconstrained", mm_dist_unconstrained},
          {"fid", fid},
          {"fid_unconstrained", fid_unconstrained},
          {"per_sample", rows}};
}

nlohmann::json HsiResult::to_json() const {
  nlohmann::json t = nlohmann::json::array();
  for (const auto& r : tasks) t.push_back(r.to_json());
  return {{"tasks", t},
          {"pooled", {{"samples", pooled_samples}, {"fid", fid}, {"fid_unconstrained", fid_unconstrained}, {"mm_dist", mm_dist},
                      {"mm_dist_unconstrained", mm_dist_unconstrained}}}};
}

std::string HsiResult::to_markdown(const std::string& command, const std::string& machine) const {
  std::ostringstream o;
  o << std::fixed;
  o << "# HSI benchmark (METHOD.md 6.4) and scene tasks\n\nCommand: `" << command << "`\n\nMachine: " << machine << "\n\n"
    << "This project's model and data (Bandai Namco Research Motion), not HumanML3D numbers. A sample fails when a goal fails "
       "or its body is implausible: an acceleration above the data's 99.9th percentile, the pelvis rising or sinking faster than "
       "the data's 99.9th percentile (0.057 m/frame: a squat-and-rise within a few frames), or a skeleton-fit residual more than 1 cm "
       "above the unconstrained motion's of the same prompt and seed (every output is fitted to a fixed skeleton, so bones keep "
       "their length; a residual is where the network bent a bone and the skeleton could not follow). The same acceleration and pelvis rules "
       "on the unconstrained motions say how much of it is the base model's. Goals are judged on the fitted motion, which is "
       "what `generate` writes.\n\n"
    << "| task | samples | constraint err (m) | failure | goal failure | implausible (unconstrained) | deepest penetration (cm) "
       "| fit residual max, cm (unconstr.) | max accel (unconstr.) | pelvis vertical speed (unconstr.) | foot skate (unconstr.) | self-penetration, cm (unconstr.) | s / sample | wall s / sample (workers) | passes |\n"
    << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& r : tasks) {
    if (r.samples == 0) {
      o << "| " << r.name << " | 0 | " << (r.notes.empty() ? "" : r.notes[0]) << " | | | | | | | | | | | | |\n";
      continue;
    }
    o << "| " << r.name << " | " << r.samples << " | " << std::setprecision(4) << r.constraint_error << " | " << std::setprecision(2)
      << 100 * r.failure_rate << "% | " << 100 * r.goal_failure_rate << "% | " << 100 * r.implausible_rate << "% ("
      << 100 * r.implausible_rate_unconstrained << "%) | " << r.deepest_penetration_cm << " | " << std::setprecision(1) << 100 * r.fit_residual_max
      << " (" << 100 * r.fit_residual_max_unconstrained << ") | " << std::setprecision(3) << r.max_acceleration << " (" << r.max_acceleration_unconstrained << ") | "
      << r.pelvis_vertical_speed << " (" << r.pelvis_vertical_speed_unconstrained << ") | "
      << r.foot_skate << " (" << r.foot_skate_unconstrained << ") | " << std::setprecision(1) << r.self_penetration_cm << " ("
      << r.self_penetration_unconstrained_cm << ") | " << std::setprecision(2) << r.seconds_per_sample << " | "
      << r.wall_seconds_per_sample << " (" << r.workers << ") | " << std::setprecision(0) << r.decoder_passes << " |\n";
  }
  o << "\n";
  if (pooled_samples > 0) {
    // FID of a few samples against hundreds of clips is mostly the clips' own spread (a handful of
    // points has no covariance in 512 dimensions): only the pooled figure is shown, controlled
    // beside unconstrained at the same count; the per-task ones stay in the JSON.
    o << "Motion quality with the learnt evaluator: MM-Dist (distance of a motion's embedding to its prompt's; lower matches "
         "the text better) per task, and FID against the split's ground truth over every task's samples together, controlled "
         "beside the unconstrained motions of the same prompts and seeds.\n\n"
      << "| task | MM-Dist | unconstrained |\n| --- | --- | --- |\n" << std::setprecision(3);
    for (const auto& r : tasks)
      if (r.samples > 0 && r.mm_dist >= 0) o << "| " << r.name << " | " << r.mm_dist << " | " << r.mm_dist_unconstrained << " |\n";
    o << "| **all tasks, " << pooled_samples << " samples** | " << mm_dist << " | " << mm_dist_unconstrained << " |\n\n";
    if (fid >= 0)
      o << "FID, all tasks: " << fid << " controlled, " << fid_unconstrained << " unconstrained (" << std::setprecision(2)
        << (fid_unconstrained > 0 ? fid / fid_unconstrained : 0) << "x).\n\n";
  }
  for (const auto& r : tasks) o << "- **" << r.name << "**: " << r.protocol << (r.routes_planned > 0 ? "; route planned" : "") << "\n";
  bool any = false;
  for (const auto& r : tasks)
    if (!r.picture.empty()) {
      if (!any) o << "\nThe first sample of each task (top view: scene, pelvis and feet, route, violations in red; side view: heights):\n\n";
      any = true;
      o << "![" << r.name << "](" << std::filesystem::path(r.picture).filename().string() << ")\n";
      if (!r.poses_picture.empty()) o << "![" << r.name << ": poses](" << std::filesystem::path(r.poses_picture).filename().string() << ")\n";
    }
  return o.str();
}

uint64_t split_seed_offset(const std::string& split) {
  if (split == "test") return 0;
  if (split == "val") return 100000;
  if (split == "train") return 200000;
  throw Error("eval hsi: --split must be train, val or test, not '" + split + "'");
}

HsiInputs hsi_inputs_from_data(const model::MotionData& data, const std::string& split, uint64_t seed) {
  ClipSampler sampler{.split = split, .min_rows = 51, .caption = CaptionPick::kFirst, .whole_tokens = false};
  if (auto why = sampler.Validate(); !why.empty()) throw Error("eval hsi: " + why);
  std::mt19937_64 rng(seed);
  HsiInputs in;
  for (const auto& s : sampler.draw(data, rng)) {
    const auto& joints = data.clips[size_t(s.clip)].joints;
    const int L = s.frames;
    HeadTargets h;
    h.prompt = {s.caption, L};
    for (int k = 0; k < 3; ++k) h.heights[size_t(k)] = joints[std::array<int, 3>{0, L / 2, L - 1}[size_t(k)]][smpl22::kHead][1].item<double>();
    in.head.push_back(h);
    const auto& t = s.caption;
    if (t.find("walk") != std::string::npos || t.find("run") != std::string::npos || t.find("jog") != std::string::npos)
      in.prompts.push_back({t, std::max(52, L)});
  }
  return in;
}

}  // namespace maskctl::evaluation
