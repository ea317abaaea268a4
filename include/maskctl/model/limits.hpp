#pragma once
// The masked core's limits in one place: what a motion's length may be and how frames map to
// tokens. A loaded model's own limit is `Generator::max_frames()` (its max_tokens times
// kFramesPerToken); these are the shipped architecture's values, and the defaults of
// TransformerConfig. The frame rate is the skeleton's (`kMotionFps`, skeleton/motion.hpp).
namespace maskctl::model {

inline constexpr int kFramesPerToken = 4;                    // the tokenizer's temporal downsampling
inline constexpr int kMaxTokens = 49;                        // layer-0 tokens of the longest motion
inline constexpr int kMaxFrames = kMaxTokens * kFramesPerToken;  // 196 frames, 9.8 s at 20 fps
inline constexpr int kMinFrames = kFramesPerToken;           // one token
// The length head picks at least this many tokens (1.2 s): datasets keep no shorter clips
// (`min_frames` in data/build_dataset.hpp).
inline constexpr int kMinPredictedTokens = 6;

}  // namespace maskctl::model
