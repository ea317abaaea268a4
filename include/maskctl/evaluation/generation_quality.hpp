#pragma once
// Unconstrained text-to-motion quality without a learned evaluator (METHOD.md 6.3, `maskctl eval
// generate`): for held-out clips, generate from one of each clip's captions at the clip's length
// and compare with the ground truth: FID_k, FID_g, foot skating ratio, max acceleration, and the
// generation latency per sample.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "maskctl/evaluation/clip_sampler.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/skeleton/skeleton_fit.hpp"

namespace maskctl::evaluation {

struct GenerationQualityOptions {
  ClipSampler clips{.count = 256};  // count 0 = all of the split
  int batch = 16;
  uint64_t seed = 1;
  double cfg = model::kCfgTextAlone;
  double cfg_residual = model::GenerateOptions{}.cfg_residual;
  int residual_layers = -1;  // model::GenerateOptions::residual_layers (-1 all)
  bool foot_lock = true;     // the fit locks planted feet (skeleton/foot_lock.hpp)
  KneeEdit foot_lock_knee = FootLockOptions{}.knee;
  // The fit's priors and iterations (skeleton_fit.hpp's defaults), to choose them on val.
  double fit_smoothness = SkeletonFitOptions{}.smoothness, fit_twist = SkeletonFitOptions{}.twist, fit_hinge = SkeletonFitOptions{}.hinge;
  int fit_iterations = SkeletonFitOptions{}.max_iterations;
  double fit_focus_above = SkeletonFitOptions{}.focus_above;
  int fit_focus_rounds = SkeletonFitOptions{}.focus_rounds;
  bool progress = true;
  // When set, the first `picture_count` samples are drawn there as pose strips
  // (render/pose_strip.hpp): the capture, the network's joints and the fitted output from the
  // side, and the network's joints from the front. Needs the geometry build.
  std::filesystem::path pictures;
  int picture_count = 6;
  std::string Validate() const;
};

struct GenerationQuality {
  GenerationQualityOptions options;
  int samples = 0;
  double fid_k = 0, fid_g = 0;
  double foot_skate_gt = 0, foot_skate_gen = 0;
  double max_accel_gt = 0, max_accel_gen = 0;
  // Bodies (issue 17): the network's joints change bone lengths; outputs are fitted to a fixed
  // skeleton. Bone-length change = largest |length / median - 1| over bones and frames, mean over
  // samples; the fit's residual in metres; and the quality of the raw joints beside the fitted.
  double bone_change_raw = 0, bone_change_gen = 0;
  double fit_residual_mean = 0, fit_residual_max_mean = 0, fit_residual_max = 0;
  // Lower bounds on each motion's max residual that no fit on its bone lengths can beat
  // (skeleton/fit_residual_bound.hpp), mean over samples: on the targets the fit saw (the locked
  // feet), on the network's raw joints, and free to choose other fixed lengths. And the share of
  // motions within issue 17's 3 cm: as fitted, and as the bound would allow.
  double fit_bound_max_mean = 0, fit_bound_raw_max_mean = 0, fit_bound_any_lengths_mean = 0;
  double fit_within_3cm = 0, fit_bound_within_3cm = 0;
  double foot_lock_shift_mean = 0;  // the foot lock's largest move per motion, m, mean over samples
  // Deepest self-penetration per motion (skeleton/self_collision.hpp), m, mean over samples.
  double self_penetration_gt = 0, self_penetration_gen = 0;
  double fid_k_raw = 0, fid_g_raw = 0, foot_skate_raw = 0;
  // Gait width (eval::step_width): mean ankle separation across the body (m) and the share of
  // frames with crossed legs, mean over samples.
  double step_width_gt = 0, step_width_gen = 0, crossed_gt = 0, crossed_gen = 0;
  double ms_per_sample = 0, seconds = 0;
  std::vector<std::string> pictures;  // PNGs written, in sample order
  nlohmann::json to_json() const;
  std::string to_markdown(const std::string& command, const std::string& machine) const;
};

GenerationQuality evaluate_generation_quality(model::Generator& generator, const model::MotionData& data,
                                              const GenerationQualityOptions& options);

struct EvalGenerationJob {
  std::filesystem::path model;  // folder with tokenizer.ckpt, t2m.ckpt, residual.ckpt
  std::filesystem::path data;   // built dataset folder
  GenerationQualityOptions options;
  std::string Validate() const { return options.Validate(); }
  GenerationQuality Run() const;
};

}  // namespace maskctl::evaluation
