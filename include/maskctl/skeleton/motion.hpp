#pragma once
// Global joint positions [T, J, 3] in metres, Y up: the currency every stage exchanges.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace maskctl {

struct JointPositions {
  int frames = 0;
  int joints = 0;
  float fps = 20.f;
  std::vector<float> xyz;  // frames * joints * 3, row-major

  float* at(int t, int j) { return xyz.data() + (size_t(t) * joints + j) * 3; }
  const float* at(int t, int j) const { return xyz.data() + (size_t(t) * joints + j) * 3; }
  static JointPositions zeros(int frames, int joints, float fps = 20.f) {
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
