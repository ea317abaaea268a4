#include "maskctl/skeleton/forward_kinematics.hpp"

#include <Eigen/Geometry>

namespace maskctl {

JointPositions forward_kinematics(const BvhClip& clip) {
  const auto& js = clip.skeleton.joints;
  const int J = int(js.size());
  const int nch = clip.skeleton.channel_count();
  JointPositions out = JointPositions::zeros(clip.frames, J, float(1.0 / clip.frame_time));
  std::vector<Eigen::Matrix3d> R(static_cast<size_t>(J));
  std::vector<Eigen::Vector3d> P(static_cast<size_t>(J));
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (int f = 0; f < clip.frames; ++f) {
    const double* v = clip.values.data() + size_t(f) * size_t(nch);
    for (int j = 0; j < J; ++j) {
      const auto& jt = js[size_t(j)];
      Eigen::Vector3d t(jt.offset[0], jt.offset[1], jt.offset[2]);
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      for (auto c : jt.channels) {
        double x = *v++;
        switch (c) {
          case Channel::Xposition: t.x() = x; break;
          case Channel::Yposition: t.y() = x; break;
          case Channel::Zposition: t.z() = x; break;
          case Channel::Xrotation: r = r * Eigen::AngleAxisd(x * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix(); break;
          case Channel::Yrotation: r = r * Eigen::AngleAxisd(x * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix(); break;
          case Channel::Zrotation: r = r * Eigen::AngleAxisd(x * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix(); break;
        }
      }
      if (jt.parent < 0) {
        P[size_t(j)] = t;
        R[size_t(j)] = r;
      } else {
        P[size_t(j)] = P[size_t(jt.parent)] + R[size_t(jt.parent)] * t;
        R[size_t(j)] = R[size_t(jt.parent)] * r;
      }
      float* o = out.at(f, j);
      for (int c = 0; c < 3; ++c) o[c] = float(P[size_t(j)][c]);
    }
  }
  return out;
}

}  // namespace maskctl
