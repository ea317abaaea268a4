#pragma once
// `maskctl train tokenizer`: a job struct (Validate, Run) that trains the RVQ tokenizer on
// random windows of the train split, evaluates reconstruction MPJPE on the val split, writes
// RUN/tokenizer.ckpt (latest, resumable), RUN/tokenizer_best.ckpt and RUN/tokenizer_log.csv.
#include <string>

#include "maskctl/model/limits.hpp"
#include "maskctl/model/tokenizer.hpp"
#include "maskctl/model/training.hpp"

namespace maskctl::model {

struct TrainTokenizerJob {
  TrainOptions opt;
  TokenizerConfig cfg;
  int window = 64;
  double joint_weight = 1.0;  // weight of the L1 loss on recovered global joints (metres)
  std::string Validate() const;
  TrainingResult Run();
};

// Mean per-joint position error (mm) of reconstructions of up to `max_clips` clips of `split`.
struct MotionData;
struct Normaliser;
double tokenizer_mpjpe_mm(Tokenizer& tok, const MotionData& data, int split, int max_clips, int max_rows = kMaxFrames,
                          std::vector<double>* per_joint = nullptr, double* root_aligned_mm = nullptr);

}  // namespace maskctl::model
