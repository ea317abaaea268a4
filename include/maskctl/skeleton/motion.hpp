#pragma once
// Global joint positions [T, J, 3] in metres, Y up: the currency every stage exchanges.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace maskctl {

// The frame rate every motion maskctl learns from, generates and optimises has (HumanML3D's):
// datasets are resampled to it, goal times in seconds convert with it.
inline constexpr float kMotionFps = 20.f;

struct JointPositions {
  int frames = 0;
  int joints = 0;
  float fps = kMotionFps;
  std::vector<float> xyz;  // frames * joints * 3, row-major

  float* at(int t, int j) { return xyz.data() + (size_t(t) * joints + j) * 3; }
  const float* at(int t, int j) const { return xyz.data() + (size_t(t) * joints + j) * 3; }
  static JointPositions zeros(int frames, int joints, float fps = kMotionFps) {
    JointPositions p;
    p.frames = frames;
    p.joints = joints;
    p.fps = fps;
    p.xyz.assign(size_t(frames) * joints * 3, 0.f);
    return p;
  }
};

// Linear resampling in time to `fps` (positions, so linear interpolation is exact for
// constant velocity and never flips).
JointPositions resample(const JointPositions& in, float fps);

}  // namespace maskctl
