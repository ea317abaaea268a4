#include "maskctl/features/recover_cpu.hpp"

#include <cmath>

namespace maskctl::features {

JointPositions recover_joints_cpu(const float* f, int rows, int stride) {
  JointPositions out = JointPositions::zeros(rows, 22);
  double theta = 0, rx = 0, rz = 0;
  for (int t = 0; t < rows; ++t) {
    const float* r = f + size_t(t) * size_t(stride);
    if (t > 0) {
      const float* prev = f + size_t(t - 1) * size_t(stride);
      theta += prev[0];
      double c = std::cos(2 * theta), s = std::sin(2 * theta);
      rx += prev[1] * c - prev[2] * s;
      rz += prev[1] * s + prev[2] * c;
    }
    double c = std::cos(2 * theta), s = std::sin(2 * theta);
    float* o = out.at(t, 0);
    o[0] = float(rx), o[1] = r[3], o[2] = float(rz);
    for (int j = 1; j < 22; ++j) {
      const float* q = r + 4 + 3 * (j - 1);
      float* g = out.at(t, j);
      g[0] = float(q[0] * c - q[2] * s + rx);
      g[1] = q[1];
      g[2] = float(q[0] * s + q[2] * c + rz);
    }
  }
  return out;
}

}  // namespace maskctl::features
