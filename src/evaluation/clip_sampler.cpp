#include "maskctl/evaluation/clip_sampler.hpp"

#include <algorithm>

#include "maskctl/model/limits.hpp"

namespace maskctl::evaluation {

std::string ClipSampler::Validate() const {
  if (split != "train" && split != "val" && split != "test") return "--split must be train, val or test";
  if (count < 0) return "--samples must be >= 0";
  if (min_rows < 1) return "clips need at least one row";
  return "";
}

std::vector<int> ClipSampler::pool(const model::MotionData& data) const {
  auto idx = data.indices(data::split_from_name(split), min_rows);
  if (originals_only)
    idx.erase(std::remove_if(idx.begin(), idx.end(), [&](int i) { return data.clips[size_t(i)].name.find("#mirror") != std::string::npos; }),
              idx.end());
  return idx;
}

std::vector<ClipSample> ClipSampler::draw(const model::MotionData& data, std::mt19937_64& rng) const {
  auto idx = pool(data);
  std::shuffle(idx.begin(), idx.end(), rng);
  if (count > 0 && int(idx.size()) > count) idx.resize(size_t(count));
  std::vector<ClipSample> out;
  for (int i : idx) {
    const auto& c = data.clips[size_t(i)];
    if (c.captions.empty()) continue;
    ClipSample s;
    s.clip = i;
    s.caption = caption == CaptionPick::kFirst ? c.captions[0] : c.captions[rng() % c.captions.size()];
    s.frames = std::min(max_frames > 0 ? max_frames : model::kMaxFrames, int(c.joints.size(0)));
    if (whole_tokens) s.frames = s.frames / model::kFramesPerToken * model::kFramesPerToken;
    out.push_back(s);
  }
  return out;
}

}  // namespace maskctl::evaluation
