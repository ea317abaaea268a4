#include "maskctl/model/evaluate_generation.hpp"

#include <chrono>
#include <random>

#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/model/limits.hpp"
#include "maskctl/model/motion_data.hpp"

namespace maskctl::model {

std::string EvalGenerationJob::Validate() const {
  if (split != "train" && split != "val" && split != "test") return "--split must be train, val or test";
  if (samples < 0) return "--samples must be >= 0";
  if (batch < 1 || batch > 1024) return "--batch must be in 1..1024";
  return "";
}

nlohmann::json EvalGenerationJob::Result::to_json() const {
  return {{"samples", samples},           {"fid_k", fid_k},
          {"fid_g", fid_g},               {"foot_skate_ground_truth", foot_skate_gt},
          {"foot_skate_generated", foot_skate_gen}, {"max_accel_ground_truth", max_accel_gt},
          {"max_accel_generated", max_accel_gen},   {"ms_per_sample", ms_per_sample},
          {"seconds", seconds}};
}

EvalGenerationJob::Result EvalGenerationJob::Run() const {
  if (auto e = Validate(); !e.empty()) throw Error("eval generate: " + e);
  auto t0 = std::chrono::steady_clock::now();
  Generator gen = Generator::load(model);
  MotionData d = MotionData::load(data);
  const auto want = data::split_from_name(split);
  std::mt19937_64 rng(seed);
  auto idx = d.evaluation_clips(want, 24, samples, rng);
  if (idx.size() < 2) throw Error({data.string()}, "fewer than 2 clips in the " + split + " split");
  Result r;
  std::vector<std::vector<double>> kg, kq, gg, gq;
  double gen_seconds = 0;
  Progress bar("eval generate", int64_t(idx.size()), true);
  for (size_t b0 = 0; b0 < idx.size(); b0 += size_t(batch)) {
    std::vector<GenerateRequest> reqs;
    std::vector<const MotionClip*> gts;
    for (size_t k = b0; k < std::min(idx.size(), b0 + size_t(batch)); ++k) {
      const auto& c = d.clips[size_t(idx[k])];
      int frames = std::min(kMaxFrames, int(c.joints.size(0))) / kFramesPerToken * kFramesPerToken;
      reqs.push_back({c.captions[rng() % c.captions.size()], frames});
      gts.push_back(&c);
    }
    GenerateOptions opt;
    opt.seed = seed + b0;
    opt.cfg = cfg;
    auto tg = std::chrono::steady_clock::now();
    auto out = gen.generate(reqs, opt);
    gen_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - tg).count();
    for (size_t k = 0; k < out.size(); ++k) {
      auto g = features::joints_from_tensor(gts[k]->joints.narrow(0, 0, std::min<int64_t>(gts[k]->joints.size(0), out[k].joints.frames)));
      const auto& q = out[k].joints;
      kg.push_back(eval::kinetic_features(g));
      kq.push_back(eval::kinetic_features(q));
      gg.push_back(eval::geometric_features(g));
      gq.push_back(eval::geometric_features(q));
      r.foot_skate_gt += eval::foot_skating_ratio(g);
      r.foot_skate_gen += eval::foot_skating_ratio(q);
      r.max_accel_gt += eval::max_acceleration(g);
      r.max_accel_gen += eval::max_acceleration(q);
      ++r.samples;
    }
    bar.advance(int64_t(out.size()));
  }
  bar.finish();
  r.fid_k = eval::frechet_distance(kg, kq);
  r.fid_g = eval::frechet_distance(gg, gq);
  r.foot_skate_gt /= r.samples, r.foot_skate_gen /= r.samples;
  r.max_accel_gt /= r.samples, r.max_accel_gen /= r.samples;
  r.ms_per_sample = 1000 * gen_seconds / r.samples;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace maskctl::model
