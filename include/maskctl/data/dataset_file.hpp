#pragma once
// The built dataset: one compact binary file of clips (features, joints, captions, split)
// with a magic, a version and a checksum, so a truncated or foreign file is an error.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace maskctl::data {

enum class Split : uint8_t { kTrain = 0, kVal = 1, kTest = 2 };
const char* split_name(Split s);
// "train", "val" or "test"; anything else is an Error naming what was given.
Split split_from_name(const std::string& name);

struct Clip {
  std::string name;  // take name (mirrored copies end in "#mirror")
  Split split = Split::kTrain;
  bool mirrored = false;
  std::vector<std::string> captions;
  int frames = 0;               // joint frames T; features have T-1 rows
  std::vector<float> features;  // (T-1) * 263, not normalised
  std::vector<float> joints;    // T * 22 * 3, canonical (floor y=0, origin, +z facing)
};

inline constexpr uint32_t kDatasetVersion = 1;

struct DatasetLimits {
  uint64_t max_clips = 10'000'000;
  uint32_t max_frames = 100'000;     // per clip
  uint32_t max_captions = 1'000;     // per clip
  uint32_t max_string = 1u << 16;    // bytes
};

void write_dataset(const std::filesystem::path& path, const std::vector<Clip>& clips);
std::vector<Clip> read_dataset(const std::filesystem::path& path, const DatasetLimits& limits = {});
std::vector<Clip> parse_dataset(const std::string& bytes, const std::string& name, const DatasetLimits& limits = {});

}  // namespace maskctl::data
