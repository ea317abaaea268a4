#pragma once
// The built dataset in memory for training: features normalised with the model's std (train
// mean/std, root channels 0:4 and foot contacts weighted x5 as in MoMask), captions, split.
#include <torch/torch.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "maskctl/data/dataset_file.hpp"

namespace maskctl::model {

struct Normaliser {
  torch::Tensor mean, std;  // [263]; std already includes the x5 weighting
  torch::Tensor normalise(const torch::Tensor& x) const { return (x - mean) / std; }
  torch::Tensor denormalise(const torch::Tensor& x) const { return x * std + mean; }
  static Normaliser from_dataset_dir(const std::filesystem::path& dir);
  std::vector<float> mean_vector() const;
  std::vector<float> std_vector() const;
  static Normaliser from_vectors(const std::vector<float>& mean, const std::vector<float>& std);
};

struct MotionClip {
  std::string name;
  data::Split split;
  std::vector<std::string> captions;
  torch::Tensor features;  // [rows, 263] normalised
  torch::Tensor joints;    // [rows + 1, 22, 3]
  int rows() const { return int(features.size(0)); }
};

struct MotionData {
  Normaliser norm;
  std::vector<MotionClip> clips;
  std::vector<int> indices(data::Split s, int min_rows = 0) const;
  // Clips to evaluate on: originals only (a mirrored copy is the same take), in an order shuffled
  // by `rng`, at most `samples` of them (0 = all).
  std::vector<int> evaluation_clips(data::Split s, int min_rows, int samples, std::mt19937_64& rng) const;
  static MotionData load(const std::filesystem::path& dir);
};

// Random windows of `window` rows from clips of `pool` (length-weighted); deterministic per rng.
torch::Tensor sample_windows(const MotionData& d, const std::vector<int>& pool, int batch, int window, std::mt19937_64& rng);

}  // namespace maskctl::model
