#pragma once
// Sums of per-joint position errors over frames (metres): global, and root-aligned (each
// frame's pelvis subtracted from both). The tokenizer's training validation and the
// reconstruction protocol (evaluation/tokenizer_reconstruction.hpp) share it.
#include <torch/torch.h>

#include <vector>

namespace maskctl::model {

struct JointErrorSums {
  std::vector<double> global = std::vector<double>(22, 0.0), root_aligned = std::vector<double>(22, 0.0);
  int64_t frames = 0;
  void add(const torch::Tensor& truth, const torch::Tensor& recon);  // [T, 22, 3] each
  double mean_mm() const;               // over frames and joints
  double root_aligned_mean_mm() const;
};

}  // namespace maskctl::model
