#include "maskctl/evaluation/length_prediction.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/model/limits.hpp"
#include "maskctl/model/maskgit.hpp"
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::evaluation {

const char* to_string(LengthReading r) {
  switch (r) {
    case LengthReading::kMode: return "mode (what generate uses)";
    case LengthReading::kMedian: return "median";
    case LengthReading::kMean: return "mean";
    case LengthReading::kTrainMedian: return "no reading: the train split's median for every caption";
  }
  return "?";
}

int predicted_frames(const torch::Tensor& length_logits_row, LengthReading reading) {
  if (reading == LengthReading::kTrainMedian) throw Error("length head: the train split's median is no reading of the head");
  const int64_t max_tokens = length_logits_row.size(0) - 1;
  if (max_tokens < model::kMinPredictedTokens) throw Error("length head: fewer lengths than the shortest predicted");
  // Generation draws among kMinPredictedTokens..max_tokens: the distribution is renormalised there.
  const torch::Tensor p = torch::softmax(length_logits_row.narrow(0, model::kMinPredictedTokens, max_tokens - model::kMinPredictedTokens + 1).to(torch::kDouble), 0);
  const auto* q = p.data_ptr<double>();
  const int64_t n = p.size(0);
  int64_t tokens = 0;
  if (reading == LengthReading::kMode) {
    tokens = p.argmax().item<int64_t>();
  } else if (reading == LengthReading::kMedian) {
    double c = 0;
    while (tokens < n - 1 && (c += q[tokens]) < 0.5) ++tokens;
  } else {
    double m = 0;
    for (int64_t k = 0; k < n; ++k) m += double(k) * q[k];
    tokens = std::llround(m);
  }
  return int(tokens + model::kMinPredictedTokens) * model::kFramesPerToken;
}

LengthPrediction evaluate_length_prediction(model::Generator& generator, const model::MotionData& data, const LengthPredictionOptions& options) {
  if (auto e = options.Validate(); !e.empty()) throw Error("eval length: " + e);
  torch::NoGradGuard ng;
  std::mt19937_64 rng(options.seed);
  ClipSampler sampler = options.clips;
  sampler.max_frames = generator.max_frames();
  const auto samples = sampler.draw(data, rng);
  if (samples.empty()) throw Error("eval length: no clips in the " + options.clips.split + " split");
  LengthPrediction r;
  r.options = options;
  r.clips = int(samples.size());
  ClipSampler train = sampler;
  train.split = "train", train.count = 0;
  std::vector<int> train_frames;
  for (const auto& s : train.draw(data, rng)) train_frames.push_back(s.frames);
  if (train_frames.empty()) throw Error("eval length: no clips in the train split");
  std::nth_element(train_frames.begin(), train_frames.begin() + train_frames.size() / 2, train_frames.end());
  const int train_median = train_frames[train_frames.size() / 2];
  const LengthReading readings[] = {LengthReading::kMode, LengthReading::kMedian, LengthReading::kMean, LengthReading::kTrainMedian};
  for (auto k : readings) r.readings.push_back({.reading = k});
  constexpr size_t kBatch = 64;
  for (size_t b0 = 0; b0 < samples.size(); b0 += kBatch) {
    std::vector<model::GenerateRequest> reqs;
    for (size_t i = b0; i < std::min(samples.size(), b0 + kBatch); ++i) reqs.push_back({samples[i].caption, samples[i].frames});
    const torch::Tensor logits = generator.masked.model->length_logits(model::encode_prompts(generator.masked, reqs).text_c);
    for (size_t i = 0; i < reqs.size(); ++i) {
      const double truth = double(reqs[i].frames) / kMotionFps;
      r.clip_length_mean_s += truth;
      r.at_longest += reqs[i].frames == generator.max_frames();
      for (auto& reading : r.readings) {
        const int frames = reading.reading == LengthReading::kTrainMedian ? train_median : predicted_frames(logits[int64_t(i)], reading.reading);
        const double d = double(frames) / kMotionFps - truth;
        reading.mean_abs_error_s += std::abs(d);
        reading.bias_s += d;
        reading.within_1s += std::abs(d) <= 1.0;
      }
    }
  }
  const double n = double(r.clips);
  r.clip_length_mean_s /= n;
  r.at_longest /= n;
  for (auto& reading : r.readings) reading.mean_abs_error_s /= n, reading.bias_s /= n, reading.within_1s /= n;
  return r;
}

nlohmann::json LengthPrediction::to_json() const {
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& x : readings)
    rs.push_back({{"reading", to_string(x.reading)}, {"mean_abs_error_s", x.mean_abs_error_s}, {"bias_s", x.bias_s}, {"within_1s", x.within_1s}});
  return {{"split", options.clips.split}, {"clips", clips}, {"clip_length_mean_s", clip_length_mean_s}, {"at_longest", at_longest}, {"readings", rs}};
}

std::string LengthPrediction::to_markdown(const std::string& command, const std::string& machine) const {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3);
  o << "# The length head against the clips' lengths (" << options.clips.split << " split)\n\nCommand: `" << command << "`\n\nMachine: " << machine
    << "\n\nWhat `generate` makes without --length: the masked transformer's length head reads the caption (each clip's first) and "
    << "picks a length in whole tokens. " << clips << " clips, " << std::setprecision(2) << clip_length_mean_s
    << " s long on average; " << std::setprecision(1) << 100 * at_longest
    << "% are as long as the longest motion the model makes, and count at that length.\n\n"
    << "| reading of the head | mean abs. error (s) | bias (s) | within 1 s |\n| --- | --- | --- | --- |\n";
  for (const auto& x : readings)
    o << "| " << to_string(x.reading) << " | " << std::setprecision(3) << x.mean_abs_error_s << " | " << x.bias_s << " | " << std::setprecision(1)
      << 100 * x.within_1s << "% |\n";
  return o.str();
}

std::string EvalLengthJob::Validate() const {
  if (model.empty()) return "--model is required";
  if (data.empty()) return "--data is required";
  return options.Validate();
}

LengthPrediction EvalLengthJob::Run() const {
  if (auto e = Validate(); !e.empty()) throw Error("eval length: " + e);
  model::Generator gen = model::Generator::load(model);
  model::MotionData d = model::MotionData::load(data);
  return naming_dataset(data, [&] { return evaluate_length_prediction(gen, d, options); });
}

}  // namespace maskctl::evaluation
