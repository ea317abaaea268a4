#include "maskctl/evaluation/joint_control.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>

#include "maskctl/control/body_prior.hpp"
#include "maskctl/control/joint_targets.hpp"
#include "maskctl/control/retry_failing.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/parallel_for.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/eval/text_motion_metrics.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/model/limits.hpp"
#include "maskctl/model/motion_data.hpp"
#include "maskctl/model/runtime.hpp"
#include "maskctl/skeleton/self_collision.hpp"
#include "maskctl/skeleton/smpl22.hpp"
#ifdef MASKCTL_HAVE_GEOMETRY
#include "maskctl/control/goal_objective.hpp"
#endif

namespace maskctl::evaluation {
using control::ControlledGenerator;
using control::JointTargets;
using Row = JointControl::Row;

namespace {

constexpr std::array<int, 6> kProtocolJoints = {0, 10, 11, 15, 20, 21};  // METHOD.md 6.1

// Controlled frames for a density: "N" keyframes or "P%" of `frames` (at least 1), capped at
// `frames`; -1 when the text is neither.
int frames_for_density(const std::string& d, int frames) {
  try {
    size_t used = 0;
    if (!d.empty() && d.back() == '%') {
      double p = std::stod(d.substr(0, d.size() - 1), &used);
      if (used != d.size() - 1 || !(p > 0 && p <= 100)) return -1;
      return std::clamp(int(std::lround(p / 100.0 * frames)), 1, frames);
    }
    int n = std::stoi(d, &used);
    if (used != d.size() || n < 1) return -1;
    return std::min(n, frames);
  } catch (const std::exception&) {
    return -1;
  }
}

std::vector<int> joint_set(const std::string& joints, std::mt19937_64& rng) {
  if (joints != "cross") return {smpl22::index_of(joints)};
  // A random non-empty subset of the six (63 in all), uniformly.
  const int bits = 1 + int(rng() % 63);
  std::vector<int> out;
  for (int k = 0; k < 6; ++k)
    if (bits & (1 << k)) out.push_back(kProtocolJoints[size_t(k)]);
  return out;
}

struct Selection {
  std::vector<int> frames, joints;
};

// Distances (metres) from the motion to the ground truth at the selected entries.
std::vector<double> distances(const JointPositions& q, const torch::Tensor& gt, const Selection& s) {
  auto g = gt.accessor<float, 3>();
  std::vector<double> e;
  for (int t : s.frames)
    for (int j : s.joints) {
      const float* p = q.at(t, j);
      double d2 = 0;
      for (int a = 0; a < 3; ++a) d2 += std::pow(double(p[a]) - double(g[t][j][a]), 2);
      e.push_back(std::sqrt(d2));
    }
  return e;
}

}  // namespace

std::string JointControlOptions::Validate() const {
  if (auto why = clips.Validate(); !why.empty()) return why;
  if (joints != "cross" && std::find(kProtocolJoints.begin(), kProtocolJoints.end(), smpl22::index_of(joints)) == kProtocolJoints.end())
    return "--joints must be pelvis, left_foot, right_foot, head, left_wrist, right_wrist or cross, not '" + joints + "'";
  if (densities.empty()) return "--densities needs at least one density";
  if (workers < 0) return "workers must be >= 0 (0: one per core)";
  for (const auto& d : densities)
    if (frames_for_density(d, model::kMaxFrames) < 0) return "density '" + d + "' is neither a keyframe count N >= 1 nor a percentage P% in (0, 100]";
  if (!(tolerance >= 0 && std::isfinite(tolerance))) return "--tolerance must be >= 0 metres";
  if (auto why = schedule.Validate(); !why.empty()) return why;
#ifndef MASKCTL_HAVE_GEOMETRY
  if (physical) return "--physical needs the geometry build (MASKCTL_WITH_GEOMETRY)";
#endif
  return "";
}

nlohmann::json JointControl::to_json() const {
  auto errors = [](const eval::ControlErrors& c) {
    return nlohmann::json{{"avg_err_m", c.avg}, {"loc_err", c.loc}, {"traj_err", c.traj}, {"traj_err_20cm", c.traj_20cm}};
  };
  auto row = [&](const Row& r) {
    return nlohmann::json{{"density", r.density},
                          {"motions", r.motions},
                          {"controlled", errors(r.controlled)},
                          {"uncontrolled", errors(r.uncontrolled)},
                          {"avg_err_half_width_m", r.avg_err_half_width},
                          {"met_fraction", r.met_fraction},
                          {"foot_skate", r.foot_skate},
                          {"foot_skate_uncontrolled", r.foot_skate_uncontrolled},
                          {"foot_skate_ground_truth", r.foot_skate_ground_truth},
                          {"self_penetration_m", r.self_penetration},
                          {"self_penetration_max_m", r.self_penetration_max},
                          {"self_penetration_uncontrolled_m", r.self_penetration_uncontrolled},
                          {"self_penetration_ground_truth_m", r.self_penetration_ground_truth},
                          {"fit_residual_max_m", r.fit_residual_max},
                          {"fit_residual_max_uncontrolled_m", r.fit_residual_max_uncontrolled},
                          {"bone_length_change_raw", r.bone_change_raw},
                          {"bone_length_change_raw_uncontrolled", r.bone_change_raw_uncontrolled},
                          {"seconds_per_motion", r.seconds_per_motion},
                          {"decoder_passes", r.decoder_passes}};
  };
  auto motions = [](const Row& r) {
    nlohmann::json m = nlohmann::json::array();
    for (const auto& x : r.per_motion)
      m.push_back({{"clip", x.clip}, {"seed", x.seed}, {"within_tolerance", x.within_tolerance}, {"avg_err_m", x.avg_err},
                   {"worst_err_m", x.worst_err}, {"worst_joint", x.worst_joint}, {"worst_frame", x.worst_frame}, {"targets", x.targets}});
    return m;
  };
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& r : rows) {
    rs.push_back(row(r));
    rs.back()["per_motion"] = motions(r);
  }
  return {{"densities", rs},
          {"mean", row(mean)},
          {"physical_goals", options.physical},
          {"regularizer", regularized},
          {"workers", workers},
          {"wall_seconds_per_motion", wall_seconds_per_motion},
          {"quality", quality.to_json()},
          {"quality_uncontrolled", quality_uncontrolled.to_json()}};
}

JointControl evaluate_joint_control(model::Generator& gen, const model::MotionData& d, const JointControlOptions& options) {
  if (auto e = options.Validate(); !e.empty()) throw Error("eval control: " + e);
  const auto& densities = options.densities;
  const auto& joints = options.joints;
  const auto& schedule = options.schedule;
  const uint64_t seed = options.seed;
  ControlledGenerator cg(gen);
  std::mt19937_64 rng(seed);
  ClipSampler sampler = options.clips;
  sampler.max_frames = gen.max_frames();
  const auto samples = sampler.draw(d, rng);
  if (samples.empty())
    throw Error("eval control: no clip of " + std::to_string(options.clips.min_rows) + " rows or more in the " + options.clips.split + " split");

  const size_t D = densities.size();
  std::vector<std::vector<eval::ControlErrors>> ctl(D), free(D);
  std::vector<std::vector<double>> avg(D);
  std::vector<double> met(D, 0), skate(D, 0), pen(D, 0), pen_max(D, 0), fit_max(D, 0), bone_raw(D, 0);
  std::vector<std::vector<JointControl::Row::Motion>> per_motion(D);
  // Per clip, not per density: the densities run as one batch, the baseline and the clip once.
  double seconds = 0, passes = 0, skate_free = 0, skate_gt = 0, pen_free = 0, pen_gt = 0, fit_max_free = 0, bone_raw_free = 0;
  auto fit_max_of = [](const model::GeneratedMotion& m) { return m.fit ? m.fit->max_residual_m : 0.0; };
  // For the learnt quality: per density, as many motions as uncontrolled ones, so FID and the
  // R-precision batch see sets of one size in every row.
  std::vector<std::vector<JointPositions>> made(D);
  std::vector<JointPositions> plain;
  std::vector<std::string> prompts;
  Progress bar("eval control", int64_t(samples.size()), options.progress);
  // Each clip's targets drawn first, in clip order from the one generator, so they do not depend
  // on how many clips then run at once.
  struct Clip {
    std::vector<Selection> sel;
    torch::Tensor gt;
    std::vector<control::ControlledMotion> uncontrolled, out;
    double seconds = 0;
    int passes = 0;  // decoder passes of the batch and of its retry
  };
  std::vector<Clip> clips(samples.size());
  for (size_t k = 0; k < samples.size(); ++k) {
    const int F = samples[k].frames;
    clips[k].gt = d.clips[size_t(samples[k].clip)].joints.narrow(0, 0, F).to(torch::kFloat).contiguous();
    clips[k].sel.resize(D);
    for (size_t r = 0; r < D; ++r) {
      std::vector<int> frames(static_cast<size_t>(F));
      std::iota(frames.begin(), frames.end(), 0);
      std::shuffle(frames.begin(), frames.end(), rng);
      frames.resize(static_cast<size_t>(frames_for_density(densities[r], F)));
      std::sort(frames.begin(), frames.end());
      clips[k].sel[r] = {frames, joint_set(joints, rng)};
    }
  }
  // Clips are independent (each its own seed), so `workers` run at once, each on one thread whatever
  // --threads says (as eval hsi: the figures stay the same for any worker or thread count).
  const int workers = std::max(1, std::min(thread_count(options.workers), int(samples.size())));
  const auto start = std::chrono::steady_clock::now();
  parallel_for(int(samples.size()), workers, [&](int ki) {
    const size_t k = size_t(ki);
    Clip& c = clips[k];
    const int F = samples[k].frames;
    const std::string& prompt = samples[k].caption;
    model::GenerateOptions opt;
    opt.seed = seed + k;
    opt.cfg = options.cfg;
    opt.fit.foot_lock.enabled = false;  // as controlled `generate` (auto): the figures stay comparable
    opt.fit.threads = 1;
    // One controlled batch, a row per density; the uncontrolled motion is generated on its own.
    JointTargets targets{torch::zeros({int64_t(D), F, 22, 3}), torch::zeros({int64_t(D), F, 22}, torch::kBool)};
    for (size_t r = 0; r < D; ++r) {
      targets.position[int64_t(r)] = c.gt;
      for (int t : c.sel[r].frames)
        for (int j : c.sel[r].joints) targets.mask[int64_t(r)][t][j] = true;
    }
    c.uncontrolled = cg.generate({{prompt, F}}, opt, schedule, {});
    std::vector<model::GenerateRequest> reqs(D, {prompt, F});
    auto t0 = std::chrono::steady_clock::now();
    auto objectives_of = [&](const control::JointTargets& t) {
      std::vector<control::JointObjective> objectives{control::joint_control_objective(t, options.tolerance)};
#ifdef MASKCTL_HAVE_GEOMETRY
      if (options.physical) {
        goals::GoalRequest physical;
        physical.prompt = prompt;
        physical.length = F;
        physical.quick.physical = true;
        for (auto& o : control::goal_objectives(std::make_shared<goals::CompiledGoals>(goals::compile_goal_request(physical))))
          objectives.push_back(std::move(o));
        objectives.push_back(control::ground_prior(features::joints_to_tensor(c.uncontrolled[0].motion.joints).unsqueeze(0)));
      }
#endif
      return objectives;
    };
    c.out = cg.generate(reqs, opt, schedule, objectives_of(targets));
    c.passes = c.out[0].report.decoder_passes;  // the batch's, shared by every row
    // Rows whose targets still fail get MaskControl's logits steps, as `generate` gives them
    // (control/retry_failing.hpp); their batch's passes add to the clip's.
    c.passes += control::retry_failing(cg, reqs, opt, schedule, [&](const std::vector<int64_t>& rows) {
      const torch::Tensor idx = torch::tensor(rows);
      return objectives_of({targets.position.index_select(0, idx), targets.mask.index_select(0, idx)});
    }, c.out);
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    bar.advance(1, prompt.substr(0, 40));
  }, [] { return model::ScopedThreadCap(1); });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (size_t k = 0; k < samples.size(); ++k) {
    const Clip& c = clips[k];
    const auto& uncontrolled = c.uncontrolled;
    const auto& out = c.out;
    const torch::Tensor& gt = c.gt;
    skate_free += eval::foot_skating_ratio(uncontrolled[0].motion.joints);
    skate_gt += eval::foot_skating_ratio(features::joints_from_tensor(gt));
    pen_free += skeleton::max_self_penetration(uncontrolled[0].motion.joints);
    pen_gt += skeleton::max_self_penetration(features::joints_from_tensor(gt));
    fit_max_free += fit_max_of(uncontrolled[0].motion);
    bone_raw_free += eval::max_bone_length_change(uncontrolled[0].motion.raw_joints);
    seconds += c.seconds / double(D);
    passes += c.passes;
    for (size_t r = 0; r < D; ++r) {
      const std::vector<double> dist = distances(out[r].motion.joints, gt, c.sel[r]);
      auto e = eval::control_errors(dist);
      ctl[r].push_back(e);
      JointControl::Row::Motion pm;
      pm.clip = d.clips[size_t(samples[k].clip)].name;
      pm.seed = seed + k;
      pm.within_tolerance = out[r].report.all_met;
      pm.avg_err = e.avg;
      pm.targets = int(dist.size());
      if (!dist.empty()) {
        const size_t w = size_t(std::max_element(dist.begin(), dist.end()) - dist.begin());
        const size_t J = c.sel[r].joints.size();  // distances() runs frames, then joints
        pm.worst_err = dist[w];
        pm.worst_frame = c.sel[r].frames[w / J];
        pm.worst_joint = smpl22::kNames[size_t(c.sel[r].joints[w % J])];
      }
      per_motion[r].push_back(pm);
      avg[r].push_back(e.avg);
      free[r].push_back(eval::control_errors(distances(uncontrolled[0].motion.joints, gt, c.sel[r])));
      met[r] += out[r].report.all_met ? 1 : 0;
      skate[r] += eval::foot_skating_ratio(out[r].motion.joints);
      const double p = skeleton::max_self_penetration(out[r].motion.joints);
      pen[r] += p;
      pen_max[r] = std::max(pen_max[r], p);
      fit_max[r] += fit_max_of(out[r].motion);
      bone_raw[r] += eval::max_bone_length_change(out[r].motion.raw_joints);
      if (options.quality.evaluator) made[r].push_back(out[r].motion.joints);
    }
    if (options.quality.evaluator) plain.push_back(uncontrolled[0].motion.joints), prompts.push_back(samples[k].caption);
  }
  bar.finish();
  JointControl res;
  res.options = options;
  res.workers = workers;
  res.wall_seconds_per_motion = wall / double(samples.size() * D);
  res.regularized = options.schedule.regularizer && gen.regularizer.model;
  // The controlled side: the mean over densities of each density's scores.
  for (size_t r = 0; r < D && options.quality.evaluator; ++r) {
    const LearntScores s = score_motions(options.quality, made[r], prompts);
    res.quality.motions = s.motions;
    res.quality.fid = (r ? res.quality.fid : 0) + s.fid / double(D);
    res.quality.r_precision_top3 = (r ? res.quality.r_precision_top3 : 0) + s.r_precision_top3 / double(D);
    res.quality.mm_dist = (r ? res.quality.mm_dist : 0) + s.mm_dist / double(D);
  }
  res.quality_uncontrolled = score_motions(options.quality, plain, prompts);
  const double n = double(samples.size());
  for (size_t r = 0; r < D; ++r) {
    Row row;
    row.density = densities[r];
    row.motions = int(samples.size());
    row.controlled = eval::mean_control_errors(ctl[r]);
    row.uncontrolled = eval::mean_control_errors(free[r]);
    row.avg_err_half_width = eval::mean_ci95(avg[r]).half_width;
    row.met_fraction = met[r] / n;
    row.foot_skate = skate[r] / n;
    row.foot_skate_uncontrolled = skate_free / n;
    row.foot_skate_ground_truth = skate_gt / n;
    row.self_penetration = pen[r] / n;
    row.self_penetration_max = pen_max[r];
    row.self_penetration_uncontrolled = pen_free / n;
    row.self_penetration_ground_truth = pen_gt / n;
    row.fit_residual_max = fit_max[r] / n, row.fit_residual_max_uncontrolled = fit_max_free / n;
    row.bone_change_raw = bone_raw[r] / n, row.bone_change_raw_uncontrolled = bone_raw_free / n;
    row.seconds_per_motion = seconds / n;
    row.decoder_passes = passes / n;
    row.per_motion = per_motion[r];
    res.rows.push_back(row);
  }
  // The tables' figure: the plain mean over densities of each column.
  Row& m = res.mean;
  m.density = "mean";
  m.motions = int(samples.size());
  m.foot_skate_uncontrolled = skate_free / n;
  m.foot_skate_ground_truth = skate_gt / n;
  m.self_penetration_uncontrolled = pen_free / n;
  m.self_penetration_ground_truth = pen_gt / n;
  m.fit_residual_max_uncontrolled = fit_max_free / n, m.bone_change_raw_uncontrolled = bone_raw_free / n;
  m.seconds_per_motion = seconds / n;
  m.decoder_passes = passes / n;
  std::vector<eval::ControlErrors> c, u;
  for (const auto& r : res.rows) {
    c.push_back(r.controlled), u.push_back(r.uncontrolled);
    m.avg_err_half_width += r.avg_err_half_width / double(D);
    m.met_fraction += r.met_fraction / double(D);
    m.foot_skate += r.foot_skate / double(D);
    m.self_penetration += r.self_penetration / double(D);
    m.self_penetration_max = std::max(m.self_penetration_max, r.self_penetration_max);
    m.fit_residual_max += r.fit_residual_max / double(D);
    m.bone_change_raw += r.bone_change_raw / double(D);
  }
  m.controlled = eval::mean_control_errors(c);
  m.uncontrolled = eval::mean_control_errors(u);
  return res;
}

std::string JointControl::to_markdown(const std::string& command, const std::string& machine) const {
  const auto& s = options.schedule;
  std::ostringstream o;
  o << "# Joint control (" << options.joints << ", " << options.clips.split << " split)\n\nCommand: `" << command << "`\n\nMachine: " << machine << "\n\n"
    << "The OmniControl protocol as MaskControl uses it (METHOD.md 6.1) on this project's model and data (Bandai Namco\n"
    << "Research Motion), not HumanML3D numbers: targets are each test clip's own global joints at frames drawn\n"
    << "uniformly inside its length (at most " << model::kMaxFrames << " frames), one of its captions the prompt. Schedule: " << s.iterations_per_step
    << " logits iterations per step at lr " << s.lr << ", " << s.final_iterations << " embedding iterations at lr " << s.final_lr;
  if (s.lr_end_ratio < 1) o << " (each cosine-decayed to " << s.lr_end_ratio << "x)";
  else o << " (constant)";
  o << ", within tolerance at " << options.tolerance << " m, early stop at " << 0.5 * options.tolerance
    << " m (batch: every motion of it).\n"
    << (regularized ? "With the Logits Regularizer (the model folder's control.ckpt)." : "Without the Logits Regularizer.") << " Uncontrolled: the same prompt and "
    << "seed without control, scored against the same targets. The densities of one clip run as one batch; seconds per\n"
    << "motion = the batch's time / its size. " << workers << " clip(s) at once; the whole run's wall time per motion: "
    << std::setprecision(2) << std::fixed << wall_seconds_per_motion << " s.\n\n" << std::defaultfloat
    << (options.physical ? "Physical goals on: feet that do not skate (foot_skating) and no self-collision (self_collision), docs/goals.md.\n" : "")
    << "Self-penetration: the deepest per motion (skeleton/self_collision.hpp), mean (max) over motions, cm. Bodies: the skeleton\n"
    << "fit's largest residual per motion (cm) and the network's raw joints' largest bone-length change, means over motions.\n\n"
    << "| density | motions | Avg. err (cm) | Loc. err | Traj. err (0.5 m) | Traj. err (0.2 m) | within tolerance | foot skate |"
    << " self-penetration (uncontrolled, ground truth) | fit residual max, cm / raw bone change (uncontrolled) | decoder passes | s/motion | uncontrolled Avg. err (cm) | uncontrolled Traj. err |\n"
    << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n" << std::fixed;
  auto row = [&](const Row& w) {
    o << "| " << w.density << " | " << w.motions << " | " << std::setprecision(2) << 100 * w.controlled.avg << " ± " << 100 * w.avg_err_half_width
      << " | " << std::setprecision(4) << w.controlled.loc << " | " << w.controlled.traj << " | " << w.controlled.traj_20cm << " | "
      << std::setprecision(3) << w.met_fraction << " | " << std::setprecision(4) << w.foot_skate << " (" << w.foot_skate_uncontrolled
      << " uncontrolled, " << w.foot_skate_ground_truth << " ground truth) | " << std::setprecision(2) << 100 * w.self_penetration << " ("
      << 100 * w.self_penetration_max << ") (" << 100 * w.self_penetration_uncontrolled << ", " << 100 * w.self_penetration_ground_truth << ") | "
      << 100 * w.fit_residual_max << " / " << w.bone_change_raw << " (" << 100 * w.fit_residual_max_uncontrolled << " / "
      << w.bone_change_raw_uncontrolled << ") | " << std::setprecision(0) << w.decoder_passes << " | "
      << std::setprecision(2) << w.seconds_per_motion << " | " << 100 * w.uncontrolled.avg << " | " << std::setprecision(4) << w.uncontrolled.traj
      << " |\n";
  };
  for (const auto& w : rows) row(w);
  row(mean);
  if (quality.mm_dist >= 0)
    o << "\nLearnt evaluator (" << quality.motions << " motions per density, the mean over densities; uncontrolled " << quality_uncontrolled.motions
      << "): FID " << std::setprecision(3) << quality.fid << " (uncontrolled " << quality_uncontrolled.fid << "), R-precision top-3 "
      << quality.r_precision_top3 << " (" << quality_uncontrolled.r_precision_top3 << "), MM-Dist " << quality.mm_dist << " ("
      << quality_uncontrolled.mm_dist << ").\n";
  return o.str();
}

ControlAblation evaluate_control_ablation(model::Generator& gen, const model::MotionData& d, const JointControlOptions& options) {
  if (!gen.regularizer.model)
    throw Error("eval control --ablation: the model folder has no control.ckpt (train one with `maskctl train control`)");
  ControlAblation a;
  JointControlOptions no_reg = options, no_opt = options, full = options;
  no_reg.schedule.regularizer = false;
  no_opt.schedule.iterations_per_step = 0;
  no_opt.schedule.final_iterations = 0;
  no_opt.schedule.retry_iterations_per_step = 0;  // no optimisation: no logits steps either
  full.schedule.regularizer = true;
  for (auto [name, o] : {std::pair{"without the regularizer", &no_reg}, {"without the optimisation", &no_opt}, {"full", &full}})
    a.arms.push_back({name, evaluate_joint_control(gen, d, *o)});
  return a;
}

nlohmann::json ControlAblation::to_json() const {
  nlohmann::json arms_json = nlohmann::json::array();
  for (const auto& arm : arms) arms_json.push_back({{"name", arm.name}, {"result", arm.result.to_json()}});
  return {{"arms", arms_json}};
}

std::string ControlAblation::to_markdown(const std::string& command, const std::string& machine) const {
  std::ostringstream o;
  if (arms.empty()) return "";
  const JointControl& first = arms.front().result;
  o << "# Control ablation (" << first.options.joints << ", " << first.options.clips.split << " split)\n\nCommand: `" << command
    << "`\n\nMachine: " << machine << "\n\n"
    << "MaskControl's ablation (METHOD.md 5.4) on this project's model and data, not HumanML3D numbers: the same " << first.mean.motions
    << " clips, prompts, targets and seeds in every row, densities " << first.rows.size() << " (";
  for (size_t i = 0; i < first.rows.size(); ++i) o << (i ? ", " : "") << first.rows[i].density;
  o << "), errors the mean over densities. No control: the uncontrolled motions scored against the same targets. Without\n"
    << "the optimisation: no logits or embedding iterations, the Logits Regularizer alone. FID against the split's ground truth,\n"
    << "R-precision top-3 (batches of " << std::min(kRPrecisionBatch, first.quality.motions) << ") and MM-Dist from the project's evaluator, each\n"
    << "density's " << first.quality.motions << " motions scored alone and the scores averaged, so every row scores sets of one size (FID of so few\n"
    << "motions is biased upward: compare rows, not other reports).\n\n"
    << "| | FID | R-precision top-3 | MM-Dist | Avg. err (cm) | Loc. err | Traj. err (0.5 m) | Traj. err (0.2 m) | within tolerance | foot skate | decoder passes | s/motion |\n"
    << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"
    << std::fixed;
  auto line = [&](const std::string& name, const LearntScores& q, const eval::ControlErrors& e, double met, double skate, double passes, double secs) {
    o << "| " << name << " | " << std::setprecision(3) << q.fid << " | " << q.r_precision_top3 << " | " << q.mm_dist << " | " << std::setprecision(2)
      << 100 * e.avg << " | " << std::setprecision(4) << e.loc << " | " << e.traj << " | " << e.traj_20cm << " | " << std::setprecision(3);
    if (met >= 0) o << met;
    else o << "-";
    o << " | " << std::setprecision(4) << skate << " | " << std::setprecision(0) << passes << " | " << std::setprecision(2) << secs << " |\n";
  };
  line("no control", first.quality_uncontrolled, first.mean.uncontrolled, -1, first.mean.foot_skate_uncontrolled, 0, -1);
  for (const auto& arm : arms) {
    const auto& m = arm.result.mean;
    line(arm.name, arm.result.quality, m.controlled, m.met_fraction, m.foot_skate, m.decoder_passes, m.seconds_per_motion);
  }
  o << "\nGround truth foot skate " << std::setprecision(4) << first.mean.foot_skate_ground_truth << ". Seconds of the uncontrolled motions are not measured (-1).\n";
  return o.str();
}

namespace {

// Loads the generator, the data and the evaluator (where asked and found), then runs `f`.
template <class F>
auto with_loaded(const EvalControlJob& job, F f) {
  if (auto e = job.Validate(); !e.empty()) throw Error("eval control: " + e);
  model::Generator gen = model::Generator::load(job.model);
  model::MotionData d = model::MotionData::load(job.data);
  JointControlOptions o = job.options;
  std::optional<model::LoadedEvaluator> ev = find_evaluator(job.model, job.evaluator, job.no_quality);
  if (ev) {
    o.quality.evaluator = &*ev;
    o.quality.ground_truth = ground_truth_embeddings(*ev, d, o.clips.split);
  }
  return naming_dataset(job.data, [&] { return f(gen, d, o); });
}

}  // namespace

JointControl EvalControlJob::Run() const {
  return with_loaded(*this, [](model::Generator& g, const model::MotionData& d, const JointControlOptions& o) { return evaluate_joint_control(g, d, o); });
}

ControlAblation EvalControlJob::RunAblation() const {
  return with_loaded(*this, [](model::Generator& g, const model::MotionData& d, const JointControlOptions& o) { return evaluate_control_ablation(g, d, o); });
}

}  // namespace maskctl::evaluation
