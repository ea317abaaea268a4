#include "maskctl/evaluation/learnt_quality.hpp"

#include <algorithm>
#include <random>

#include "maskctl/core/error.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/eval/text_motion_metrics.hpp"
#include "maskctl/evaluation/clip_sampler.hpp"
#include "maskctl/features/joint_tensor.hpp"

namespace maskctl::evaluation {

nlohmann::json LearntScores::to_json() const {
  return {{"motions", motions}, {"fid", fid}, {"r_precision_top3", r_precision_top3}, {"mm_dist", mm_dist}};
}

LearntScores score_motions(const LearntQuality& q, const std::vector<JointPositions>& motions, const std::vector<std::string>& prompts) {
  if (!q.evaluator || motions.empty()) return LearntScores{int(motions.size())};
  if (motions.size() != prompts.size()) throw Error("learnt quality: one prompt per motion expected");
  return score_embeddings(q.evaluator->embed_motions(motions), q.evaluator->embed_captions(prompts), q.ground_truth);
}

LearntScores score_embeddings(const eval::Rows& m, const eval::Rows& t, const eval::Rows& ground_truth) {
  LearntScores s;
  s.motions = int(m.size());
  if (m.empty()) return s;
  if (m.size() != t.size()) throw Error("learnt quality: one text embedding per motion expected");
  s.mm_dist = eval::matching_distance(t, m);
  const size_t batch = std::min(m.size(), size_t(kRPrecisionBatch)), batches = m.size() / batch;
  s.r_precision_top3 = 0;
  for (size_t b = 0; b < batches; ++b) {
    const auto from = long(b * batch), to = long((b + 1) * batch);
    s.r_precision_top3 += eval::r_precision(eval::Rows(t.begin() + from, t.begin() + to), eval::Rows(m.begin() + from, m.begin() + to), 3)[2] /
                          double(batches);
  }
  if (ground_truth.size() >= 2 && m.size() >= 2) s.fid = eval::frechet_distance(ground_truth, m, eval::FeatureScaling::kNone);
  return s;
}

std::optional<model::LoadedEvaluator> find_evaluator(const std::filesystem::path& model_folder, const std::filesystem::path& given, bool skip) {
  if (skip) return std::nullopt;
  const std::filesystem::path path = given.empty() ? model_folder / "evaluator.ckpt" : given;
  if (given.empty() && !std::filesystem::exists(path)) return std::nullopt;
  return model::load_evaluator(path);
}

std::vector<std::vector<double>> ground_truth_embeddings(model::LoadedEvaluator& evaluator, const model::MotionData& data,
                                                         const std::string& split) {
  ClipSampler sampler{.split = split, .whole_tokens = false};
  if (auto why = sampler.Validate(); !why.empty()) throw Error("ground truth: " + why);
  std::mt19937_64 rng(1);
  std::vector<JointPositions> truth;
  for (const auto& s : sampler.draw(data, rng))
    truth.push_back(features::joints_from_tensor(data.clips[size_t(s.clip)].joints.narrow(0, 0, s.frames)));
  return evaluator.embed_motions(truth);
}

}  // namespace maskctl::evaluation
