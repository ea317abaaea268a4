#pragma once
// `maskctl eval generate`: unconstrained text-to-motion quality without a learned evaluator
// (METHOD.md 6.3): for test-split clips, generate from one of each clip's captions at the clip's
// length and compare with the ground truth: FID_k, FID_g, foot skating ratio, max acceleration,
// and the generation latency per sample.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace maskctl::model {

struct EvalGenerationJob {
  std::filesystem::path model;  // folder with tokenizer.ckpt, t2m.ckpt, residual.ckpt
  std::filesystem::path data;   // built dataset folder
  std::string split = "test";
  int samples = 256;            // clips (0 = all of the split)
  int batch = 16;
  uint64_t seed = 1;
  double cfg = 4.0;
  std::string Validate() const;
  struct Result {
    int samples = 0;
    double fid_k = 0, fid_g = 0;
    double foot_skate_gt = 0, foot_skate_gen = 0;
    double max_accel_gt = 0, max_accel_gen = 0;
    double ms_per_sample = 0, seconds = 0;
    nlohmann::json to_json() const;
  };
  Result Run() const;
};

}  // namespace maskctl::model
