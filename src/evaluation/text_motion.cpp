#include "maskctl/evaluation/text_motion.hpp"

#include <chrono>
#include <iomanip>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/features/joint_tensor.hpp"

namespace maskctl::evaluation {

std::string TextMotionOptions::Validate() const {
  if (auto why = clips.Validate(); !why.empty()) return why;
  if (repeats < 1 || repeats > 1000) return "--repeats must be in 1..1000";
  if (batch < 2 || batch > 1024) return "--batch must be in 2..1024";
  if (gen_batch < 1 || gen_batch > 1024) return "--gen-batch must be in 1..1024";
  if (diversity_pairs < 1) return "--diversity-pairs must be >= 1";
  return "";
}

std::string EvalTextMotionJob::Validate() const {
  if (evaluator.empty()) return "--evaluator checkpoint is required";
  return options.Validate();
}

static nlohmann::json mi(const eval::MeanInterval& m) { return {{"mean", m.mean}, {"ci95", m.half_width}}; }

nlohmann::json TextMotion::Side::to_json() const {
  return {{"r_precision_top1", mi(top1)}, {"r_precision_top2", mi(top2)}, {"r_precision_top3", mi(top3)},
          {"fid", mi(fid)},               {"mm_dist", mi(mm_dist)},       {"diversity", mi(diversity)}};
}

nlohmann::json TextMotion::to_json() const {
  nlohmann::json j = {{"samples_per_repeat", samples_per_repeat}, {"repeats", repeats}, {"ground_truth", ground_truth.to_json()},
                      {"seconds", seconds}};
  if (has_generated) {
    j["generated"] = generated.to_json();
    j["generation_ms_per_sample"] = generation_ms_per_sample;
    j["cfg"] = options.cfg;
    j["cfg_residual"] = options.cfg_residual;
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
  TextMotion::Side summary() const {
    return {eval::mean_ci95(top1), eval::mean_ci95(top2), eval::mean_ci95(top3),
            eval::mean_ci95(fid),  eval::mean_ci95(mm),   eval::mean_ci95(div)};
  }
};

}  // namespace

std::string TextMotion::to_markdown(const std::string& command, const std::string& machine) const {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3);
  auto cell = [&](const eval::MeanInterval& m) {
    std::ostringstream c;
    c << std::fixed << std::setprecision(3) << m.mean << " ± " << m.half_width;
    return c.str();
  };
  o << "# Text-motion metrics (" << options.clips.split << " split)\n\nCommand: `" << command << "`\n\nMachine: " << machine << "\n\n"
    << "**This project's evaluator (`maskctl train evaluator`, trained on this project's train split) on this\n"
    << "project's data (Bandai Namco Research Motion); not HumanML3D numbers and not comparable with them.**\n\n"
    << samples_per_repeat << " (caption, motion) pairs per repeat, " << repeats << " repeats (each a fresh shuffle, caption draw"
    << (has_generated ? " and generation" : "") << "); R-precision in batches of " << options.batch
    << "; mean ± 95% interval (1.96 std / sqrt(repeats)).\n\n"
    << "| metric | ground truth |" << (has_generated ? " generated |" : "") << "\n| --- | --- |" << (has_generated ? " --- |" : "") << "\n";
  auto row = [&](const char* name, const eval::MeanInterval& a, const eval::MeanInterval& b) {
    o << "| " << name << " | " << cell(a) << " |" << (has_generated ? " " + cell(b) + " |" : "") << "\n";
  };
  row("R-precision top-1", ground_truth.top1, generated.top1);
  row("R-precision top-2", ground_truth.top2, generated.top2);
  row("R-precision top-3", ground_truth.top3, generated.top3);
  row("FID (vs ground truth)", ground_truth.fid, generated.fid);
  row("MM-Dist", ground_truth.mm_dist, generated.mm_dist);
  row("Diversity", ground_truth.diversity, generated.diversity);
  if (has_generated)
    o << "\nGenerated top-3 / ground-truth top-3: " << generated.top3.mean / ground_truth.top3.mean << " (target >= 0.9).\n"
      << "Generation: " << std::setprecision(1) << generation_ms_per_sample << " ms per sample (batch " << options.gen_batch
      << ", guidance scale " << options.cfg << ", residual layers " << options.cfg_residual << ").\n";
  return o.str();
}

TextMotion evaluate_text_motion(model::LoadedEvaluator& ev, model::Generator* generator, const model::MotionData& d,
                                const TextMotionOptions& options) {
  if (auto e = options.Validate(); !e.empty()) throw Error("eval text-motion: " + e);
  auto t0 = std::chrono::steady_clock::now();
  const bool gen = generator != nullptr;
  const int batch = options.batch, pairs = options.diversity_pairs, repeats = options.repeats;
  const uint64_t seed = options.seed;
  ClipSampler sampler = options.clips;
  if (generator) sampler.max_frames = generator->max_frames();
  size_t n = sampler.pool(d).size() / size_t(batch) * size_t(batch);
  if (sampler.count > 0) n = std::min(n, size_t(sampler.count) / size_t(batch) * size_t(batch));
  if (n == 0)
    throw Error("eval text-motion: fewer than " + std::to_string(batch) + " clips of >= " + std::to_string(sampler.min_rows) + " rows in the " +
                sampler.split + " split");
  if (int(n) < pairs)
    std::cerr << "eval text-motion: warning: " << n << " samples per repeat, fewer than --diversity-pairs " << pairs
              << "; diversity uses " << n << " pairs\n";
  sampler.count = int(n);
  TextMotion r;
  r.options = options;
  r.samples_per_repeat = int(n);
  r.repeats = repeats;
  r.has_generated = gen;
  Values gt, gv;
  double gen_seconds = 0;
  Progress bar("eval text-motion", int64_t(repeats) * int64_t(n), options.progress);
  for (int rep = 0; rep < repeats; ++rep) {
    std::mt19937_64 rng(seed * 1000003 + uint64_t(rep));
    const auto samples = sampler.draw(d, rng);
    std::vector<std::string> captions;
    std::vector<JointPositions> truth;
    std::vector<int> frames;
    for (const auto& s : samples) {
      captions.push_back(s.caption);
      truth.push_back(features::joints_from_tensor(d.clips[size_t(s.clip)].joints.narrow(0, 0, s.frames)));
      frames.push_back(s.frames);
    }
    eval::Rows text = ev.embed_captions(captions), truth_emb = ev.embed_motions(truth);
    gt.add(text, truth_emb, truth_emb, batch, pairs, seed + uint64_t(rep));
    if (gen) {
      std::vector<JointPositions> made;
      for (size_t b0 = 0; b0 < n; b0 += size_t(options.gen_batch)) {
        std::vector<model::GenerateRequest> reqs;
        for (size_t k = b0; k < std::min(n, b0 + size_t(options.gen_batch)); ++k) reqs.push_back({captions[k], frames[k]});
        model::GenerateOptions opt;
        opt.seed = seed * 7919 + uint64_t(rep) * 100003 + b0;
        opt.cfg = options.cfg;
        opt.cfg_residual = options.cfg_residual;
        auto tg = std::chrono::steady_clock::now();
        auto out = generator->generate(reqs, opt);
        gen_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - tg).count();
        for (auto& o : out) made.push_back(std::move(o.joints));
        bar.advance(int64_t(out.size()));
      }
      gv.add(text, ev.embed_motions(made), truth_emb, batch, pairs, seed + uint64_t(rep));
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

TextMotion EvalTextMotionJob::Run() const {
  if (auto e = Validate(); !e.empty()) throw Error("eval text-motion: " + e);
  model::LoadedEvaluator ev = model::load_evaluator(evaluator);
  std::optional<model::Generator> generator;
  if (!model.empty()) generator = model::Generator::load(model);
  model::MotionData d = model::MotionData::load(data);
  return naming_dataset(data, [&] { return evaluate_text_motion(ev, generator ? &*generator : nullptr, d, options); });
}

}  // namespace maskctl::evaluation
