#pragma once
// What a caller asks of generation (prompt, length, sampling options) and what it gets back:
// shared by plain generation (model/generator.hpp), the MaskGIT loop (model/maskgit.hpp) and
// controlled generation.
#include <torch/torch.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "maskctl/data/wordnet.hpp"
#include "maskctl/skeleton/motion.hpp"
#include "maskctl/skeleton/skeleton_fit.hpp"

namespace maskctl::model {

// Classifier-free guidance scale, chosen on val for each use (models/default/README.md, "CFG per
// use"): text alone at 3 (over 3 seeds FID_k, foot skating, the learnt FID and MM-Dist all better
// than at METHOD.md's 4, R-precision the same); under goals at 4 (at 3 the low ceiling failed
// 3 of 16 against 1, and bodies under scene goals went deeper into themselves). GenerateOptions::cfg
// left unset takes the one of its use.
inline constexpr double kCfgTextAlone = 3.0;
inline constexpr double kCfgUnderGoals = 4.0;

struct GenerateOptions {
  int steps = 10;
  // Unset: kCfgTextAlone in Generator::generate, kCfgUnderGoals in controlled generation (and in
  // the plain motion it is held to: control/goal_generation.hpp).
  std::optional<double> cfg;
  double cfg_or(double use_default) const { return cfg.value_or(use_default); }
  double cfg_residual = 5.0;
  double temperature = 1.0;
  // Residual layers drawn and decoded (issue 18's measurement): -1 all Q-1, 0 the layer-0 codes
  // alone. Layers past it are not drawn (no residual pass) and hold code -1, which the decoder's
  // embedding skips, so the motion is what the first 1 + residual_layers quantizers make.
  int residual_layers = -1;
  double topk_ratio = 0.9;  // keep ceil((1 - ratio) * K) logits
  uint64_t seed = 0;
  // Prompts up to this many per call run on one intra-op thread (see ScopedThreadCap); 0 = never
  // cap. Off by default: on an idle machine one prompt is faster on all threads than capped
  // (bench/results/model.md); the cap helps only when other work holds the cores.
  int single_thread_max_batch = 0;
  // Outputs on a fixed skeleton (issue 17): the network's joints are fitted with the Ceres
  // skeleton fit, and `joints` holds the fitted ones, which the BVH reproduces exactly. False
  // keeps the network's joints (`--raw-joints`).
  bool fit_skeleton = true;
  // With the feet locked where they are on the floor (skeleton/foot_lock.hpp). The CLI turns it
  // off under goals (`generate --foot-lock auto`, `eval hsi`, `eval control`: in every fit it
  // raised implausible failures, bench/results/foot_lock.md); controlled generation then tries it
  // once at the end instead (ControlSchedule::lock_feet_where_goals_hold). A library caller of
  // controlled generation sets `fit.foot_lock.enabled` itself, the same for the unconstrained
  // reference and the controlled motion.
  SkeletonFitOptions fit{.foot_lock = {}};
  // "" when usable. A NaN guidance scale reached torch's sampler as NaN probabilities before.
  std::string Validate() const;
};

struct GenerateRequest {
  std::string prompt;
  int frames = -1;  // -1: the length head chooses
};

struct GeneratedMotion {
  std::string prompt;
  int tokens = 0;
  JointPositions joints;            // fitted to a fixed skeleton unless GenerateOptions::fit_skeleton is false
  JointPositions raw_joints;        // what the network decoded
  std::optional<SkeletonFitResult> fit;  // the fit behind `joints` (pose, residual), when made
  torch::Tensor codes;       // [tokens, Q]
  std::vector<std::string> unknown_words;
  std::vector<data::WordMapping> mapped_words;  // unknown words read as known ones (WordNet)
  // False when every word was dropped (or there were none: "!!!"): the model saw only padding,
  // so the motion is what it makes of no text at all.
  bool follows_text = true;
};

// Sets raw_joints from joints and, when options.fit_skeleton, fits: joints become the fit's.
void fit_output_skeleton(GeneratedMotion& motion, const GenerateOptions& options);

}  // namespace maskctl::model
