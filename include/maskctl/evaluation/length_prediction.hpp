#pragma once
// How well the masked transformer's length head picks a motion's length from its caption
// (`maskctl eval length`; issue 18's "a better length choice"): what `generate` makes when no
// --length is given. One caption per held-out clip against that clip's length (in whole tokens,
// capped at the generator's longest), for three readings of the head's distribution over lengths:
// its mode (what generation uses), its median and its mean; and, as the floor any reading of the
// caption must beat, one length for every caption: the train split's median.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "maskctl/evaluation/clip_sampler.hpp"
#include "maskctl/model/generator.hpp"

namespace maskctl::evaluation {

enum class LengthReading { kMode, kMedian, kMean, kTrainMedian };
const char* to_string(LengthReading r);

struct LengthPredictionOptions {
  ClipSampler clips{.caption = CaptionPick::kFirst};  // count 0 = the whole split
  uint64_t seed = 1;
  std::string Validate() const { return clips.Validate(); }
};

struct LengthPrediction {
  struct Reading {
    LengthReading reading = LengthReading::kMode;
    double mean_abs_error_s = 0;  // |predicted - clip's| in seconds, mean over clips
    double bias_s = 0;            // predicted - clip's, mean
    double within_1s = 0;         // share of clips predicted within 1 s
  };
  LengthPredictionOptions options;
  int clips = 0;
  double clip_length_mean_s = 0;
  double at_longest = 0;  // share of clips as long as the generator's longest motion (their length is cut there)
  std::vector<Reading> readings;  // mode, median, mean, the train split's median
  nlohmann::json to_json() const;
  std::string to_markdown(const std::string& command, const std::string& machine) const;
};

// The length in frames each reading picks from one row of length logits (over 0..max_tokens
// tokens), among model::kMinPredictedTokens..max_tokens as generation does.
int predicted_frames(const torch::Tensor& length_logits_row, LengthReading reading);

LengthPrediction evaluate_length_prediction(model::Generator& generator, const model::MotionData& data,
                                            const LengthPredictionOptions& options);

struct EvalLengthJob {
  std::filesystem::path model;  // generator folder
  std::filesystem::path data;   // built dataset folder
  LengthPredictionOptions options;
  std::string Validate() const;
  LengthPrediction Run() const;
};

}  // namespace maskctl::evaluation
