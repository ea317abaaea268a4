#include "maskctl/skeleton/motion.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "maskctl/core/error.hpp"

namespace maskctl {

JointPositions resample(const JointPositions& in, float fps) {
  if (!(fps > 0 && fps <= 1000) || !(in.fps > 0 && in.fps <= 1000))
    throw Error("resample: frame rates in (0, 1000] expected, found " + std::to_string(in.fps) + " -> " + std::to_string(fps));
  if (in.frames == 0 || std::abs(in.fps - fps) < 1e-4f * fps) {
    JointPositions out = in;
    out.fps = fps;
    return out;
  }
  double duration = double(in.frames - 1) / in.fps;
  int n = int(std::floor(duration * fps + 1e-3)) + 1;
  JointPositions out = JointPositions::zeros(n, in.joints, fps);
  for (int k = 0; k < n; ++k) {
    double src = double(k) / fps * in.fps;
    int a = std::min(int(std::floor(src)), in.frames - 1);
    int b = std::min(a + 1, in.frames - 1);
    float w = float(src - a);
    for (int j = 0; j < in.joints; ++j)
      for (int c = 0; c < 3; ++c) out.at(k, j)[c] = (1 - w) * in.at(a, j)[c] + w * in.at(b, j)[c];
  }
  return out;
}

}  // namespace maskctl
