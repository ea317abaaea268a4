#include "maskctl/skeleton/smpl_bvh.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl {
using Eigen::Matrix3d;
using Eigen::Vector3d;
namespace sj = smpl22;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kCm = 100.0;

Vector3d pos(const JointPositions& p, int t, int j) {
  const float* a = p.at(t, j);
  return Vector3d(a[0], a[1], a[2]) * kCm;
}

// A frame whose y axis is `up` and whose x axis is `across` made orthogonal to it.
Matrix3d frame_from(const Vector3d& up, const Vector3d& across, const Matrix3d& fallback) {
  if (up.norm() < 1e-9) return fallback;
  Vector3d y = up.normalized();
  Vector3d x = across - across.dot(y) * y;
  if (x.norm() < 1e-9) return fallback;
  x.normalize();
  Matrix3d F;
  F.col(0) = x;
  F.col(1) = y;
  F.col(2) = x.cross(y);
  return F;
}

// R = Rz(z) Rx(x) Ry(y); returns the solution (z, x, y) nearest to `prev` (degrees).
Vector3d euler_zxy(const Matrix3d& R, const Vector3d& prev) {
  double x = std::asin(std::clamp(R(2, 1), -1.0, 1.0));
  double z, y;
  if (std::abs(R(2, 1)) < 1 - 1e-9) {
    z = std::atan2(-R(0, 1), R(1, 1));
    y = std::atan2(-R(2, 0), R(2, 2));
  } else {  // gimbal lock: put everything in z
    y = 0;
    z = std::atan2(R(1, 0), R(0, 0));
  }
  auto near = [](double a, double ref) {  // a + 2k pi nearest to ref
    return a + 2 * kPi * std::round((ref - a) / (2 * kPi));
  };
  Vector3d pr = prev * kPi / 180;
  Vector3d s1(near(z, pr[0]), near(x, pr[1]), near(y, pr[2]));
  Vector3d s2(near(z + kPi, pr[0]), near(kPi - x, pr[1]), near(y + kPi, pr[2]));
  Vector3d best = (s1 - pr).squaredNorm() <= (s2 - pr).squaredNorm() ? s1 : s2;
  return best * 180 / kPi;
}

bool is_multi_child(int j) { return j == sj::kPelvis || j == sj::kSpine3; }
int single_child(int j) {
  for (int k = 0; k < sj::kJoints; ++k)
    if (sj::kParents[size_t(k)] == j) return k;
  return -1;
}
}  // namespace

BvhClip smpl_positions_to_bvh(const JointPositions& p) {
  if (p.joints != sj::kJoints) throw Error("BVH export: 22 joints expected, got " + std::to_string(p.joints));
  if (p.frames < 1) throw Error("BVH export: empty motion");
  const int T = p.frames;
  std::vector<std::array<Matrix3d, sj::kJoints>> F(static_cast<size_t>(T));
  auto full_frame = [&](int t, int j, const Matrix3d& fb) {
    if (j == sj::kPelvis)
      return frame_from(pos(p, t, sj::kSpine1) - pos(p, t, 0), pos(p, t, sj::kLeftHip) - pos(p, t, sj::kRightHip), fb);
    return frame_from(pos(p, t, sj::kNeck) - pos(p, t, sj::kSpine3),
                      pos(p, t, sj::kLeftCollar) - pos(p, t, sj::kRightCollar), fb);
  };
  // Offsets of children of multi-child joints: mean over frames in the parent's frame. Bones
  // of single chains: rest direction times the mean length.
  std::array<Vector3d, sj::kJoints> off;
  for (auto& o : off) o.setZero();
  Matrix3d prev0 = Matrix3d::Identity(), prev9 = Matrix3d::Identity();
  for (int t = 0; t < T; ++t) {
    prev0 = full_frame(t, 0, prev0);
    prev9 = full_frame(t, 9, prev9);
    for (int k = 1; k < sj::kJoints; ++k) {
      int a = sj::kParents[size_t(k)];
      Vector3d d = pos(p, t, k) - pos(p, t, a);
      if (a == 0) off[size_t(k)] += prev0.transpose() * d / T;
      else if (a == 9) off[size_t(k)] += prev9.transpose() * d / T;
      else {
        Vector3d u(sj::kRestDirections[size_t(k)][0], sj::kRestDirections[size_t(k)][1], sj::kRestDirections[size_t(k)][2]);
        off[size_t(k)] += u * d.norm() / T;
      }
    }
  }
  for (int t = 0; t < T; ++t) {
    auto& Ft = F[size_t(t)];
    for (int j = 0; j < sj::kJoints; ++j) {
      int par = sj::kParents[size_t(j)];
      Matrix3d Fp = par < 0 ? Matrix3d::Identity() : Ft[size_t(par)];
      Matrix3d fallback = t > 0 ? F[size_t(t - 1)][size_t(j)] : Fp;
      if (is_multi_child(j)) {
        Ft[size_t(j)] = full_frame(t, j, fallback);
        continue;
      }
      int k = single_child(j);
      if (k < 0) {
        Ft[size_t(j)] = Fp;  // leaf: no rotation of its own
        continue;
      }
      Vector3d from = Fp * off[size_t(k)], to = pos(p, t, k) - pos(p, t, j);
      if (from.norm() < 1e-9 || to.norm() < 1e-9) {
        Ft[size_t(j)] = Fp;
        continue;
      }
      Ft[size_t(j)] = Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix() * Fp;
    }
  }
  BvhClip clip;
  clip.frame_time = 1.0 / p.fps;
  clip.frames = T;
  std::vector<int> bvh_index(sj::kJoints);
  for (int j = 0; j < sj::kJoints; ++j) {
    SkeletonJoint J;
    J.name = std::string(sj::kNames[size_t(j)]);
    J.parent = j == 0 ? -1 : bvh_index[size_t(sj::kParents[size_t(j)])];
    for (int c = 0; c < 3; ++c) J.offset[size_t(c)] = j == 0 ? 0.0 : off[size_t(j)][c];
    if (j == 0) J.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
    J.channels.insert(J.channels.end(), {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation});
    bvh_index[size_t(j)] = int(clip.skeleton.joints.size());
    clip.skeleton.joints.push_back(J);
    if (single_child(j) < 0 && !is_multi_child(j)) {
      SkeletonJoint e;
      e.name = J.name + "_end";
      e.parent = bvh_index[size_t(j)];
      e.end_site = true;
      for (int c = 0; c < 3; ++c) e.offset[size_t(c)] = 5.0 * sj::kRestDirections[size_t(j)][size_t(c)];
      clip.skeleton.joints.push_back(e);
    }
  }
  const int nch = clip.skeleton.channel_count();
  clip.values.assign(size_t(T) * size_t(nch), 0.0);
  std::vector<Vector3d> prev(sj::kJoints, Vector3d::Zero());
  for (int t = 0; t < T; ++t) {
    double* v = clip.values.data() + size_t(t) * size_t(nch);
    Vector3d root = pos(p, t, 0);
    *v++ = root.x(), *v++ = root.y(), *v++ = root.z();
    for (int j = 0; j < sj::kJoints; ++j) {
      int par = sj::kParents[size_t(j)];
      Matrix3d L = par < 0 ? F[size_t(t)][0] : Matrix3d(F[size_t(t)][size_t(par)].transpose() * F[size_t(t)][size_t(j)]);
      Vector3d e = euler_zxy(L, prev[size_t(j)]);
      prev[size_t(j)] = e;
      *v++ = e[0], *v++ = e[1], *v++ = e[2];
    }
  }
  return clip;
}

}  // namespace maskctl
