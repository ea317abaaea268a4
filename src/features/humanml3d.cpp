#include "maskctl/features/humanml3d.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "maskctl/skeleton/joint_position.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/gaussian_filter.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::features {
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
namespace sj = smpl22;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Rotation about +y by angle a applied to v (right-handed).
Vector3d rot_y(double a, const Vector3d& v) {
  double c = std::cos(a), s = std::sin(a);
  return {c * v.x() + s * v.z(), v.y(), -s * v.x() + c * v.z()};
}

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

// Global rotation that takes unit u to unit v by the shortest arc.
Matrix3d between(const Vector3d& u, const Vector3d& v) {
  return Quaterniond::FromTwoVectors(u, v).toRotationMatrix();
}
}  // namespace

std::vector<double> facing_yaw(const JointPositions& p, const Options& opt) {
  std::vector<Vector3d> fwd(size_t(p.frames));
  Vector3d last(0, 0, 1);
  for (int t = 0; t < p.frames; ++t) {
    Vector3d across = (joint_position(p, t, sj::kRightHip) - joint_position(p, t, sj::kLeftHip)) +
                      (joint_position(p, t, sj::kRightShoulder) - joint_position(p, t, sj::kLeftShoulder));
    Vector3d f = Vector3d::UnitY().cross(across);
    if (f.norm() < 1e-9) f = last;  // degenerate pose: keep the previous facing
    fwd[size_t(t)] = last = f.normalized();
  }
  fwd = gaussian_filter(fwd, opt.facing_sigma, int(std::lround(4 * opt.facing_sigma)), Vector3d(Vector3d::Zero()));  // truncate 4, as scipy
  std::vector<double> yaw(size_t(p.frames));
  for (int t = 0; t < p.frames; ++t) {
    double a = std::atan2(fwd[size_t(t)].x(), fwd[size_t(t)].z());
    yaw[size_t(t)] = t == 0 ? a : yaw[size_t(t - 1)] + wrap(a - yaw[size_t(t - 1)]);
  }
  return yaw;
}

JointPositions canonicalize(const JointPositions& in, const Options& opt) {
  if (in.joints != sj::kJoints) throw Error("canonicalize: 22 joints expected, got " + std::to_string(in.joints));
  if (in.frames < 1) throw Error("canonicalize: empty motion");
  JointPositions p = in;
  float floor = 1e30f;
  for (int t = 0; t < p.frames; ++t)
    for (int j = 0; j < p.joints; ++j) floor = std::min(floor, p.at(t, j)[1]);
  Vector3d o(p.at(0, 0)[0], 0, p.at(0, 0)[2]);
  double yaw0 = facing_yaw(in, opt)[0];
  for (int t = 0; t < p.frames; ++t)
    for (int j = 0; j < p.joints; ++j) {
      float* a = p.at(t, j);
      Vector3d v = rot_y(-yaw0, Vector3d(a[0] - o.x(), a[1] - floor, a[2] - o.z()));
      a[0] = float(v.x()), a[1] = float(v.y()), a[2] = float(v.z());
    }
  return p;
}

std::vector<float> from_joints(const JointPositions& p, const Options& opt) {
  if (p.joints != sj::kJoints) throw Error("features: 22 joints expected, got " + std::to_string(p.joints));
  if (p.frames < 2) throw Error("features: at least 2 frames needed, got " + std::to_string(p.frames));
  const int T = p.frames;
  // Root rotation r_t turns the body's facing onto +z: a rotation about y by -yaw_t.
  std::vector<double> yaw = facing_yaw(p, opt);
  std::vector<float> f(size_t(T - 1) * kDim, 0.f);
  for (int t = 0; t + 1 < T; ++t) {
    float* r = f.data() + size_t(t) * kDim;
    double a0 = -yaw[size_t(t)], a1 = -yaw[size_t(t + 1)];
    r[kRootYawRate] = float(0.5 * (a1 - a0));  // half-angle, as the delta quaternion's y part
    Vector3d root0 = joint_position(p, t, 0), root1 = joint_position(p, t + 1, 0);
    Vector3d v = rot_y(a1, root1 - root0);
    r[kRootVelXZ] = float(v.x());
    r[kRootVelXZ + 1] = float(v.z());
    r[kRootHeight] = float(root0.y());
    for (int j = 1; j < sj::kJoints; ++j) {
      Vector3d q = rot_y(a0, joint_position(p, t, j) - Vector3d(root0.x(), 0, root0.z()));
      for (int c = 0; c < 3; ++c) r[kRicBegin + 3 * (j - 1) + c] = float(q[c]);
    }
    // Local rotations along the kinematic chains (swing only: positions carry no twist).
    std::array<Matrix3d, sj::kJoints> global;
    global[0] = Eigen::AngleAxisd(yaw[size_t(t)], Vector3d::UnitY()).toRotationMatrix();
    std::array<Matrix3d, sj::kJoints> local;
    for (auto& l : local) l.setIdentity();
    for (const auto& chain : sj::kChains) {
      for (size_t k = 0; k + 1 < chain.size() && chain[k + 1] >= 0; ++k) {
        int a = chain[k], b = chain[k + 1];
        Vector3d u(sj::kRestDirections[size_t(b)][0], sj::kRestDirections[size_t(b)][1],
                   sj::kRestDirections[size_t(b)][2]);
        Vector3d d = joint_position(p, t, b) - joint_position(p, t, a);
        Vector3d v2 = d.norm() > 1e-9 ? Vector3d(d.normalized()) : Vector3d(global[size_t(a)] * u);
        Matrix3d swing = between(u, v2);
        local[size_t(b)] = global[size_t(a)].transpose() * swing;
        global[size_t(b)] = swing;
      }
    }
    for (int j = 1; j < sj::kJoints; ++j)
      for (int c = 0; c < 2; ++c)
        for (int rr = 0; rr < 3; ++rr) r[kRotBegin + 6 * (j - 1) + 3 * c + rr] = float(local[size_t(j)](rr, c));
    for (int j = 0; j < sj::kJoints; ++j) {
      Vector3d q = rot_y(a0, joint_position(p, t + 1, j) - joint_position(p, t, j));
      for (int c = 0; c < 3; ++c) r[kVelBegin + 3 * j + c] = float(q[c]);
    }
    const int feet[4] = {sj::kLeftAnkle, sj::kLeftFoot, sj::kRightAnkle, sj::kRightFoot};
    for (int k = 0; k < 4; ++k) {
      double d2 = (joint_position(p, t + 1, feet[k]) - joint_position(p, t, feet[k])).squaredNorm();
      r[kContactBegin + k] = d2 < opt.contact_threshold ? 1.f : 0.f;
    }
  }
  return f;
}

JointPositions mirror(const JointPositions& in) {
  JointPositions out = in;
  for (int t = 0; t < in.frames; ++t)
    for (int j = 0; j < in.joints; ++j) {
      const float* a = in.at(t, sj::kMirror[size_t(j)]);
      float* o = out.at(t, j);
      o[0] = -a[0], o[1] = a[1], o[2] = a[2];
    }
  return out;
}

}  // namespace maskctl::features
