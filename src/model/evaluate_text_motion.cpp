#include "maskctl/model/evaluate_text_motion.hpp"

#include <chrono>
#include <optional>
#include <random>

#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/model/evaluator.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/model/limits.hpp"
#include "maskctl/model/model_files.hpp"
#include "maskctl/model/motion_data.hpp"

namespace maskctl::model {

std::string EvalTextMotionJob::Validate() const {
  if (split != "train" && split != "val" && split != "test") return "--split must be train, val or test";
  if (evaluator.empty()) return "--evaluator checkpoint is required";
  if (repeats < 1 || repeats > 1000) return "--repeats must be in 1..1000";
  if (batch < 2 || batch > 1024) return "--batch must be in 2..1024";
  if (gen_batch < 1 || gen_batch > 1024) return "--gen-batch must be in 1..1024";
  if (diversity_pairs < 1) return "--diversity-pairs must be >= 1";
  if (max_samples < 0) return "--samples must be >= 0";
  return "";
}

static nlohmann::json mi(const eval::MeanInterval& m) { return {{"mean", m.mean}, {"ci95", m.half_width}}; }

nlohmann::json EvalTextMotionJob::Side::to_json() const {
  return {{"r_precision_top1", mi(top1)}, {"r_precision_top2", mi(top2)}, {"r_precision_top3", mi(top3)},
          {"fid", mi(fid)},               {"mm_dist", mi(mm_dist)},       {"diversity", mi(diversity)}};
}

nlohmann::json EvalTextMotionJob::Result::to_json() const {
  nlohmann::json j = {{"samples_per_repeat", samples_per_repeat}, {"repeats", repeats}, {"ground_truth", ground_truth.to_json()},
                      {"seconds", seconds}};
  if (has_generated) {
    j["generated"] = generated.to_json();
    j["generation_ms_per_sample"] = generation_ms_per_sample;
    j["top3_ratio_generated_to_ground_truth"] = generated.top3.mean / ground_truth.top3.mean;
  }
  return j;
}

namespace {

struct Values {
  std::vector<double> top1, top2, top3, fid, mm, div;
  void add(const eval::Rows& text, const eval::Rows& motion, const eval::Rows& reference, int batch, int pairs, uint64_t seed) {
    double t[3] = {0, 0, 0};
    const size_t nb = text.size() / size_t(batch);
    for (size_t b = 0; b < nb; ++b) {
      eval::Rows tb(text.begin() + long(b * size_t(batch)), text.begin() + long((b + 1) * size_t(batch)));
      eval::Rows mb(motion.begin() + long(b * size_t(batch)), motion.begin() + long((b + 1) * size_t(batch)));
      auto r = eval::r_precision(tb, mb, 3);
      for (int k = 0; k < 3; ++k) t[k] += r[size_t(k)] / double(nb);
    }
    top1.push_back(t[0]), top2.push_back(t[1]), top3.push_back(t[2]);
    mm.push_back(eval::matching_distance(text, motion));
    fid.push_back(eval::frechet_distance(reference, motion, eval::FeatureScaling::kNone));
    div.push_back(eval::diversity(motion, std::min<int>(pairs, int(motion.size())), seed));
  }
  EvalTextMotionJob::Side summary() const {
    return {eval::mean_ci95(top1), eval::mean_ci95(top2), eval::mean_ci95(top3),
            eval::mean_ci95(fid),  eval::mean_ci95(mm),   eval::mean_ci95(div)};
  }
};

}  // namespace

EvalTextMotionJob::Result EvalTextMotionJob::Run() const {
  if (auto e = Validate(); !e.empty()) throw Error("eval text-motion: " + e);
  auto t0 = std::chrono::steady_clock::now();
  LoadedEvaluator ev = load_evaluator(evaluator);
  const bool gen = !model.empty();
  std::optional<Generator> generator;
  if (gen) generator = Generator::load(model);
  MotionData d = MotionData::load(data);
  const auto want = data::split_from_name(split);
  auto idx = d.indices(want, 24);
  size_t n = idx.size() / size_t(batch) * size_t(batch);
  if (max_samples > 0) n = std::min(n, size_t(max_samples) / size_t(batch) * size_t(batch));
  if (n == 0) throw Error({data.string()}, "fewer than " + std::to_string(batch) + " clips of >= 24 rows in the " + split + " split");
  if (int(n) < diversity_pairs)
    std::cerr << "eval text-motion: warning: " << n << " samples per repeat, fewer than --diversity-pairs " << diversity_pairs
              << "; diversity uses " << n << " pairs\n";
  Result r;
  r.samples_per_repeat = int(n);
  r.repeats = repeats;
  r.has_generated = gen;
  Values gt, gv;
  double gen_seconds = 0;
  Progress bar("eval text-motion", int64_t(repeats) * int64_t(n), progress);
  for (int rep = 0; rep < repeats; ++rep) {
    std::mt19937_64 rng(seed * 1000003 + uint64_t(rep));
    auto order = idx;
    std::shuffle(order.begin(), order.end(), rng);
    order.resize(n);
    std::vector<std::string> captions;
    std::vector<JointPositions> truth;
    std::vector<int> frames;
    for (int i : order) {
      const auto& c = d.clips[size_t(i)];
      int f = std::min(kMaxFrames, int(c.joints.size(0))) / kFramesPerToken * kFramesPerToken;
      captions.push_back(c.captions[rng() % c.captions.size()]);
      truth.push_back(features::joints_from_tensor(c.joints.narrow(0, 0, f)));
      frames.push_back(f);
    }
    eval::Rows text = ev.embed_captions(captions), truth_emb = ev.embed_motions(truth);
    gt.add(text, truth_emb, truth_emb, batch, diversity_pairs, seed + uint64_t(rep));
    if (gen) {
      std::vector<JointPositions> made;
      for (size_t b0 = 0; b0 < n; b0 += size_t(gen_batch)) {
        std::vector<GenerateRequest> reqs;
        for (size_t k = b0; k < std::min(n, b0 + size_t(gen_batch)); ++k) reqs.push_back({captions[k], frames[k]});
        GenerateOptions opt;
        opt.seed = seed * 7919 + uint64_t(rep) * 100003 + b0;
        opt.cfg = cfg;
        auto tg = std::chrono::steady_clock::now();
        auto out = generator->generate(reqs, opt);
        gen_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - tg).count();
        for (auto& o : out) made.push_back(std::move(o.joints));
        bar.advance(int64_t(out.size()));
      }
      gv.add(text, ev.embed_motions(made), truth_emb, batch, diversity_pairs, seed + uint64_t(rep));
    } else {
      bar.advance(int64_t(n));
    }
  }
  bar.finish();
  r.ground_truth = gt.summary();
  if (gen) {
    r.generated = gv.summary();
    r.generation_ms_per_sample = 1000 * gen_seconds / double(n * size_t(repeats));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace maskctl::model
