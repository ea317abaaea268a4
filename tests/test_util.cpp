#include "test_util.hpp"

#include <Eigen/Geometry>

#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::test {

JointPositions synthetic_turn(int frames, double turn, double speed, double fps) {
  namespace sj = smpl22;
  const double len[22] = {0, 0.1, 0.1, 0.12, 0.4, 0.4, 0.13, 0.4, 0.4, 0.06, 0.14, 0.14, 0.12, 0.08, 0.08, 0.1, 0.12, 0.12, 0.27, 0.27, 0.25, 0.25};
  JointPositions p = JointPositions::zeros(frames, 22, float(fps));
  Eigen::Vector3d root(0.3, 0.95, -0.2);
  double yaw0 = 0.7;
  for (int t = 0; t < frames; ++t) {
    double s = double(t) / std::max(1, frames - 1);
    double yaw = yaw0 + turn * s;
    Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
    if (t > 0) root += R * Eigen::Vector3d(0, 0, speed / fps);
    double phase = 2 * 3.14159265 * t / 20.0;
    Eigen::Vector3d g[22];
    g[0] = root + Eigen::Vector3d(0, 0.02 * std::sin(2 * phase), 0);
    for (int j = 1; j < 22; ++j) {
      Eigen::Vector3d d(sj::kRestDirections[size_t(j)][0], sj::kRestDirections[size_t(j)][1], sj::kRestDirections[size_t(j)][2]);
      // Swing the legs and arms a little so joints move relative to each other.
      double swing = (j == 4 || j == 7 || j == 10 || j == 19) ? 0.4 * std::sin(phase) : (j == 5 || j == 8 || j == 11 || j == 18) ? -0.4 * std::sin(phase) : 0.0;
      Eigen::Vector3d dl = Eigen::AngleAxisd(swing, Eigen::Vector3d::UnitX()) * d;
      g[j] = g[sj::kParents[size_t(j)]] + R * dl * len[j];
    }
    for (int j = 0; j < 22; ++j)
      for (int c = 0; c < 3; ++c) p.at(t, j)[c] = float(g[j][c]);
  }
  return p;
}

}  // namespace maskctl::test
