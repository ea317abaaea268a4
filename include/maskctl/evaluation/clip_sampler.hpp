#pragma once
// Which held-out clips an evaluation protocol uses, with which caption and at which length: one
// sampler for every protocol, so "the test split's clips" means the same everywhere.
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "maskctl/core/error.hpp"
#include "maskctl/model/motion_data.hpp"

namespace maskctl::evaluation {

struct ClipSample {
  int clip = 0;         // index into MotionData::clips
  std::string caption;  // the prompt
  int frames = 0;       // the length to generate and compare at
};

enum class CaptionPick { kRandom, kFirst };

struct ClipSampler {
  std::string split = "test";
  int min_rows = 24;            // clips shorter than this are left out
  int count = 0;                // at most this many (0 = all)
  bool originals_only = true;   // a mirrored copy is the same take
  CaptionPick caption = CaptionPick::kRandom;
  bool whole_tokens = true;     // frames rounded down to a multiple of model::kFramesPerToken
  int max_frames = 0;           // longest length drawn; 0 = model::kMaxFrames (protocols set the generator's)
  std::string Validate() const;
  // The clips that may be drawn, in the dataset's order.
  std::vector<int> pool(const model::MotionData& data) const;
  // The pool shuffled by `rng`, cut to `count`, then one caption each in that order; frames are
  // the clip's length up to max_frames. The same rng state gives the same samples.
  std::vector<ClipSample> draw(const model::MotionData& data, std::mt19937_64& rng) const;
};

// Runs a protocol for a job that loaded `data`: an error that names no file ("no clips in the
// test split") is re-thrown naming the dataset folder.
template <class Protocol>
auto naming_dataset(const std::filesystem::path& data, Protocol&& protocol) -> decltype(protocol()) {
  try {
    return protocol();
  } catch (const Error& e) {
    if (!e.where().file.empty()) throw;
    throw Error({data.string()}, e.bare_message());
  }
}

}  // namespace maskctl::evaluation
