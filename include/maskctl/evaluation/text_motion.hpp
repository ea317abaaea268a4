#pragma once
// The learnt text-motion metrics (METHOD.md 6.2, `maskctl eval text-motion`) with this project's
// evaluator: R-precision top-1/2/3 in batches of 32, FID, MM-Dist and diversity, for the ground
// truth and for motions generated from the same captions at the same lengths, over `repeats`
// reshuffles (each with fresh generations), reported as mean and 95% interval. These are this
// project's evaluator on this project's data, not HumanML3D numbers.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "maskctl/eval/text_motion_metrics.hpp"
#include "maskctl/evaluation/clip_sampler.hpp"
#include "maskctl/model/evaluator.hpp"
#include "maskctl/model/generator.hpp"

namespace maskctl::evaluation {

struct TextMotionOptions {
  // Mirrored copies count here (each is a distinct (caption, motion) pair for retrieval); count:
  // pairs per repeat, rounded down to whole batches (0 = the whole split).
  ClipSampler clips{.originals_only = false};
  int repeats = 10;
  int batch = 32;                   // R-precision batch
  int gen_batch = 32;               // prompts per generation call
  int diversity_pairs = 300;
  uint64_t seed = 1;
  double cfg = model::kCfgTextAlone;
  double cfg_residual = model::GenerateOptions{}.cfg_residual;
  bool progress = true;
  std::string Validate() const;
};

struct TextMotion {
  struct Side {  // one of ground truth / generated, each metric as mean and 95% interval
    eval::MeanInterval top1, top2, top3, fid, mm_dist, diversity;
    nlohmann::json to_json() const;
  };
  TextMotionOptions options;
  int samples_per_repeat = 0, repeats = 0;
  Side ground_truth, generated;
  bool has_generated = false;
  double generation_ms_per_sample = 0, seconds = 0;
  nlohmann::json to_json() const;
  std::string to_markdown(const std::string& command, const std::string& machine) const;
};

// `generator` null: the ground truth alone.
TextMotion evaluate_text_motion(model::LoadedEvaluator& evaluator, model::Generator* generator, const model::MotionData& data,
                                const TextMotionOptions& options);

struct EvalTextMotionJob {
  std::filesystem::path model;      // generator folder; empty = ground truth only
  std::filesystem::path evaluator;  // evaluator checkpoint
  std::filesystem::path data;       // built dataset folder
  TextMotionOptions options;
  std::string Validate() const;
  TextMotion Run() const;
};

}  // namespace maskctl::evaluation
