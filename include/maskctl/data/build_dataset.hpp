#pragma once
// `maskctl data build`: a source tree (BVH mocap with labels, or a HumanML3D tree) -> the
// built dataset folder: dataset.bin (clips), mean.npy / std.npy (train only), vocab.txt,
// meta.json (what was read, skipped and why).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "maskctl/data/dataset_file.hpp"

namespace maskctl::data {

struct BuildOptions {
  std::string source;                 // "bvh:DIR" or "humanml3d:DIR"
  std::filesystem::path out;
  std::filesystem::path phrases;      // phrasing table for BVH labels
  std::filesystem::path retarget_map; // empty = built-in Bandai Namco map
  int threads = 0;                    // 0 = all cores
  int captions_per_clip = 3;
  bool mirror = true;
  int min_frames = 24;                // at 20 fps (1.2 s: 6 tokens)
  double val_fraction = 0.05, test_fraction = 0.10;
  bool progress = true;
};

struct BuildReport {
  int files_seen = 0;
  int clips = 0;           // source clips kept (before mirroring)
  int clips_written = 0;   // including mirrored copies
  long long frames = 0;    // 20 fps frames of kept source clips
  double hours = 0;
  int vocabulary = 0;
  int split_clips[3] = {0, 0, 0};  // source clips per split
  std::vector<std::pair<std::string, std::string>> skipped;  // file, reason
  double seconds = 0;
  std::string to_text() const;
};

BuildReport build_dataset(const BuildOptions& opt);

// The split of a take: a stable hash of its name, so reruns and other machines agree and all
// windows and the mirrored copy of one take fall in the same split.
Split split_of_take(const std::string& take, double val_fraction, double test_fraction);

// Per-channel mean and std over the rows of `clips` in `split`, with each group's std replaced
// by the group's mean std (HumanML3D), floored at 1e-4.
void feature_stats(const std::vector<Clip>& clips, Split split, std::vector<float>& mean, std::vector<float>& std);

}  // namespace maskctl::data
