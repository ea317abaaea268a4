#pragma once
// Motion quality through the learnt text-motion evaluator (model/evaluator.hpp, METHOD.md 6.2),
// for benchmarks that judge controlled motion beside the unconstrained model's: FID against the
// split's ground truth, R-precision top-3 and MM-Dist against each motion's own prompt.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "maskctl/model/evaluator.hpp"
#include "maskctl/model/motion_data.hpp"
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::evaluation {

struct LearntQuality {
  model::LoadedEvaluator* evaluator = nullptr;    // none: not measured
  std::vector<std::vector<double>> ground_truth;  // embeddings of the split's clips (empty: no FID)
};

struct LearntScores {
  int motions = 0;
  double fid = -1, r_precision_top3 = -1, mm_dist = -1;  // -1 where not measured
  nlohmann::json to_json() const;
};

// The R-precision batch of METHOD.md 6.2; fewer motions make one batch of all of them.
inline constexpr int kRPrecisionBatch = 32;

// Scores motions[i] made from prompts[i]. FID needs at least 2 motions and 2 ground-truth rows.
LearntScores score_motions(const LearntQuality& quality, const std::vector<JointPositions>& motions, const std::vector<std::string>& prompts);
// The same from embeddings already made (motion[i] matched with text[i]), for callers that pool
// them across runs; an empty `ground_truth` gives no FID.
LearntScores score_embeddings(const std::vector<std::vector<double>>& motion, const std::vector<std::vector<double>>& text,
                              const std::vector<std::vector<double>>& ground_truth);

// The evaluator a benchmark scores with: `given` where one is named (it must load), else the model
// folder's evaluator.ckpt where the folder has one; none where `skip` (--no-quality) or none is found.
std::optional<model::LoadedEvaluator> find_evaluator(const std::filesystem::path& model_folder, const std::filesystem::path& given, bool skip);

// The ground truth: the evaluator's embeddings of every original clip of the split (at its
// length, up to model::kMaxFrames).
std::vector<std::vector<double>> ground_truth_embeddings(model::LoadedEvaluator& evaluator, const model::MotionData& data,
                                                         const std::string& split);

}  // namespace maskctl::evaluation
