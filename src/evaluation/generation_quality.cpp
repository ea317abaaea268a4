#include "maskctl/evaluation/generation_quality.hpp"

#include <chrono>
#include <iomanip>
#include <random>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/skeleton/fit_residual_bound.hpp"
#include "maskctl/skeleton/self_collision.hpp"
#include "maskctl/features/joint_tensor.hpp"
#if MASKCTL_HAVE_GEOMETRY
#include "maskctl/render/pose_strip.hpp"
#endif

namespace maskctl::evaluation {

std::string GenerationQualityOptions::Validate() const {
  if (auto why = clips.Validate(); !why.empty()) return why;
  if (batch < 1 || batch > 1024) return "--batch must be in 1..1024";
  if (residual_layers < -1) return "--residual-layers must be -1 (all) or >= 0";
  if (!(fit_smoothness >= 0) || !(fit_twist >= 0) || !(fit_hinge >= 0)) return "--fit-smoothness, --fit-twist and --fit-hinge must be >= 0";
  if (fit_iterations < 0 || fit_iterations > 1000) return "--fit-iterations must be in 0..1000";
  if (!(fit_focus_above >= 0)) return "--fit-focus-above must be >= 0 metres";
  if (fit_focus_rounds < 0 || fit_focus_rounds > 100) return "--fit-focus-rounds must be in 0..100";
  if (picture_count < 0 || picture_count > 1000) return "--picture-count must be in 0..1000";
#if !MASKCTL_HAVE_GEOMETRY
  if (!pictures.empty()) return "--pictures needs the geometry build (Cairo)";
#endif
  return "";
}

namespace {

// One sample as a pose strip: what the network made beside the capture, before and after the fit.
std::string draw_sample(const std::filesystem::path& dir, int index, const std::string& caption, const JointPositions& truth,
                        const JointPositions& raw, const JointPositions& fitted) {
#if MASKCTL_HAVE_GEOMETRY
  std::ostringstream name;
  name << std::setw(3) << std::setfill('0') << index << ".png";
  const std::filesystem::path png = dir / name.str();
  render::PoseStrip s;
  s.rows = {{&truth, "capture", render::PoseView::kSide},
            {&raw, "network", render::PoseView::kSide},
            {&fitted, "fitted", render::PoseView::kSide},
            {&raw, "network", render::PoseView::kFront}};
  s.title = "\"" + caption + "\"";
  s.row_height = 240;
  render::render_pose_strip(s, png);
  return png.string();
#else
  (void)dir, (void)index, (void)caption, (void)truth, (void)raw, (void)fitted;
  return "";
#endif
}

}  // namespace

nlohmann::json GenerationQuality::to_json() const {
  return {{"samples", samples},           {"fid_k", fid_k},
          {"fid_g", fid_g},               {"foot_skate_ground_truth", foot_skate_gt},
          {"foot_skate_generated", foot_skate_gen}, {"max_accel_ground_truth", max_accel_gt},
          {"max_accel_generated", max_accel_gen},   {"ms_per_sample", ms_per_sample},
          {"bone_length_change_raw", bone_change_raw}, {"bone_length_change_generated", bone_change_gen},
          {"fit_residual_mean_m", fit_residual_mean}, {"fit_residual_max_mean_m", fit_residual_max_mean},
          {"fit_residual_max_m", fit_residual_max}, {"fit_residual_max_bound_mean_m", fit_bound_max_mean},
          {"fit_residual_max_bound_raw_mean_m", fit_bound_raw_max_mean}, {"fit_residual_max_bound_any_lengths_mean_m", fit_bound_any_lengths_mean},
          {"fit_max_within_3cm", fit_within_3cm}, {"fit_bound_within_3cm", fit_bound_within_3cm}, {"fid_k_raw", fid_k_raw}, {"fid_g_raw", fid_g_raw},
          {"foot_skate_raw", foot_skate_raw},      {"self_penetration_ground_truth_m", self_penetration_gt},
          {"self_penetration_generated_m", self_penetration_gen}, {"residual_layers", options.residual_layers}, {"cfg", options.cfg}, {"cfg_residual", options.cfg_residual},
          {"foot_lock", options.foot_lock}, {"foot_lock_shift_max_mean_m", foot_lock_shift_mean}, {"seconds", seconds},
          {"step_width_ground_truth_m", step_width_gt}, {"step_width_generated_m", step_width_gen},
          {"crossed_legs_ground_truth", crossed_gt}, {"crossed_legs_generated", crossed_gen}, {"pictures", pictures}};
}

std::string GenerationQuality::to_markdown(const std::string& command, const std::string& machine) const {
  std::ostringstream o;
  o << std::fixed << std::setprecision(4);
  o << "# Unconstrained generation vs ground truth (" << options.clips.split << " split)\n\nCommand: `" << command << "`\n\nMachine: " << machine
    << "\n\nThis project's model on this project's data (Bandai Namco Research Motion); FID_k / FID_g use the\n"
    << "hand-crafted kinetic and geometric features of src/eval/motion_metrics.cpp, not a learned evaluator,\n"
    << "and are not HumanML3D numbers. One caption per clip, at the clip's length (at most " << model::kMaxFrames << " frames), "
    << "guidance scale " << std::setprecision(2) << options.cfg << " (residual layers " << options.cfg_residual << ")" << std::setprecision(4) << "."
    << (options.residual_layers >= 0 ? " Residual layers drawn: " + std::to_string(options.residual_layers) + "." : "") << "\n\n"
    << "| metric | ground truth | generated |\n| --- | --- | --- |\n"
    << "| samples | " << samples << " | " << samples << " |\n"
    << "| FID_k (vs ground truth) | 0 | " << fid_k << " |\n| FID_g (vs ground truth) | 0 | " << fid_g << " |\n"
    << "| foot skating ratio | " << foot_skate_gt << " | " << foot_skate_gen << " |\n"
    << "| max acceleration (m/frame^2) | " << max_accel_gt << " | " << max_accel_gen << " |\n"
    << "| self-penetration (deepest per motion, mean, m) | " << self_penetration_gt << " | " << self_penetration_gen << " |\n"
    << "| bone-length change (largest relative change from the median, mean over samples) | | " << bone_change_gen << " (network's raw joints " << bone_change_raw << ") |\n"
    << "| skeleton-fit residual mean / mean of max / max (m) | | " << fit_residual_mean << " / " << fit_residual_max_mean << " / " << fit_residual_max << " |\n"
    << "| lower bound on each max for any fit on these bones: targets the fit saw / raw joints / any fixed lengths (mean, m) | | " << fit_bound_max_mean << " / " << fit_bound_raw_max_mean << " / " << fit_bound_any_lengths_mean << " |\n"
    << "| motions with max residual <= 3 cm: fitted / the bound's best | | " << fit_within_3cm << " / " << fit_bound_within_3cm << " |\n"
    << "| foot lock: largest horizontal move of a foot (mean over samples, m) | | " << (options.foot_lock ? std::to_string(foot_lock_shift_mean) : std::string("off")) << " |\n"
    << "| raw joints: FID_k / FID_g / foot skating | | " << fid_k_raw << " / " << fid_g_raw << " / " << foot_skate_raw << " |\n"
    << "| step width: ankles apart across the body (mean, m) / share of frames with crossed legs | " << step_width_gt << " / " << crossed_gt
    << " | " << step_width_gen << " / " << crossed_gen << " |\n"
    << "| generation latency (ms/sample, batch " << options.batch << ") | | " << std::setprecision(1) << ms_per_sample << " |\n";
  if (!pictures.empty()) {
    // Linked as seen from a report written beside the pictures' folder (bench/results/).
    o << "\nPose strips of the first " << pictures.size() << " samples (" << options.pictures.string()
      << "): the capture, the network's joints and the fitted output from the side, the network's joints from the front.\n\n";
    for (const auto& p : pictures) {
      const std::filesystem::path png(p);
      o << "![" << png.stem().string() << "](" << (options.pictures.filename() / png.filename()).string() << ")\n";
    }
  }
  return o.str();
}

GenerationQuality evaluate_generation_quality(model::Generator& gen, const model::MotionData& d, const GenerationQualityOptions& options) {
  if (auto e = options.Validate(); !e.empty()) throw Error("eval generate: " + e);
  auto t0 = std::chrono::steady_clock::now();
  std::mt19937_64 rng(options.seed);
  ClipSampler sampler = options.clips;
  sampler.max_frames = gen.max_frames();
  const auto samples = sampler.draw(d, rng);
  if (samples.size() < 2) throw Error("eval generate: fewer than 2 clips in the " + options.clips.split + " split");
  GenerationQuality r;
  r.options = options;
  if (!options.pictures.empty()) std::filesystem::create_directories(options.pictures);
  eval::PairedMotionFeatures pairs, raw_pairs;
  double gen_seconds = 0;
  Progress bar("eval generate", int64_t(samples.size()), options.progress);
  const size_t batch = size_t(options.batch);
  for (size_t b0 = 0; b0 < samples.size(); b0 += batch) {
    std::vector<model::GenerateRequest> reqs;
    for (size_t k = b0; k < std::min(samples.size(), b0 + batch); ++k) reqs.push_back({samples[k].caption, samples[k].frames});
    model::GenerateOptions opt;
    opt.seed = options.seed + b0;
    opt.cfg = options.cfg;
    opt.cfg_residual = options.cfg_residual;
    opt.residual_layers = options.residual_layers;
    opt.fit.foot_lock.enabled = options.foot_lock;
    opt.fit.foot_lock.knee = options.foot_lock_knee;
    opt.fit.smoothness = options.fit_smoothness, opt.fit.twist = options.fit_twist, opt.fit.hinge = options.fit_hinge;
    opt.fit.max_iterations = options.fit_iterations;
    opt.fit.focus_above = options.fit_focus_above, opt.fit.focus_rounds = options.fit_focus_rounds;
    auto tg = std::chrono::steady_clock::now();
    auto out = gen.generate(reqs, opt);
    gen_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - tg).count();
    for (size_t k = 0; k < out.size(); ++k) {
      const auto& truth = d.clips[size_t(samples[b0 + k].clip)].joints;
      auto g = features::joints_from_tensor(truth.narrow(0, 0, std::min<int64_t>(truth.size(0), out[k].joints.frames)));
      const auto& q = out[k].joints;
      pairs.add(g, q);
      raw_pairs.add(g, out[k].raw_joints);
      r.bone_change_raw += eval::max_bone_length_change(out[k].raw_joints);
      r.bone_change_gen += eval::max_bone_length_change(q);
      if (out[k].fit) {
        r.fit_residual_mean += out[k].fit->mean_residual_m;
        r.fit_residual_max_mean += out[k].fit->max_residual_m;
        r.fit_residual_max = std::max(r.fit_residual_max, out[k].fit->max_residual_m);
        r.foot_lock_shift_mean += out[k].fit->foot_lock_shift_max_m;
        const FitResidualBound& bound = out[k].fit->residual_bound;
        r.fit_bound_max_mean += bound.max_m;
        r.fit_bound_any_lengths_mean += bound.any_lengths_m;
        r.fit_bound_raw_max_mean += fit_residual_bound(out[k].raw_joints, out[k].fit->pose.body).max_m;
        r.fit_within_3cm += out[k].fit->max_residual_m <= 0.03 ? 1 : 0;
        r.fit_bound_within_3cm += bound.max_m <= 0.03 ? 1 : 0;
      }
      r.self_penetration_gt += skeleton::max_self_penetration(g);
      r.self_penetration_gen += skeleton::max_self_penetration(q);
      r.max_accel_gt += eval::max_acceleration(g);
      r.max_accel_gen += eval::max_acceleration(q);
      if (!options.pictures.empty() && r.samples < options.picture_count)
        r.pictures.push_back(draw_sample(options.pictures, r.samples, samples[b0 + k].caption, g, out[k].raw_joints, q));
      ++r.samples;
    }
    bar.advance(int64_t(out.size()));
  }
  bar.finish();
  r.fid_k = pairs.fid_k();
  r.fid_g = pairs.fid_g();
  r.foot_skate_gt = pairs.foot_skate_ref(), r.foot_skate_gen = pairs.foot_skate_made();
  r.step_width_gt = pairs.step_width_ref(), r.step_width_gen = pairs.step_width_made();
  r.crossed_gt = pairs.crossed_ref(), r.crossed_gen = pairs.crossed_made();
  r.max_accel_gt /= r.samples, r.max_accel_gen /= r.samples;
  r.self_penetration_gt /= r.samples, r.self_penetration_gen /= r.samples;
  r.bone_change_raw /= r.samples, r.bone_change_gen /= r.samples;
  r.fit_residual_mean /= r.samples, r.fit_residual_max_mean /= r.samples, r.foot_lock_shift_mean /= r.samples;
  r.fit_bound_max_mean /= r.samples, r.fit_bound_raw_max_mean /= r.samples, r.fit_bound_any_lengths_mean /= r.samples;
  r.fit_within_3cm /= r.samples, r.fit_bound_within_3cm /= r.samples;
  r.fid_k_raw = raw_pairs.fid_k(), r.fid_g_raw = raw_pairs.fid_g(), r.foot_skate_raw = raw_pairs.foot_skate_made();
  r.ms_per_sample = 1000 * gen_seconds / r.samples;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

GenerationQuality EvalGenerationJob::Run() const {
  if (auto e = Validate(); !e.empty()) throw Error("eval generate: " + e);
  model::Generator gen = model::Generator::load(model);
  model::MotionData d = model::MotionData::load(data);
  return naming_dataset(data, [&] { return evaluate_generation_quality(gen, d, options); });
}

}  // namespace maskctl::evaluation
