#include "maskctl/skeleton/body_pose.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "maskctl/skeleton/joint_position.hpp"
#include "maskctl/core/error.hpp"

namespace maskctl {
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
namespace sj = smpl22;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kCm = 100.0;

Vector3d rest_direction(int j) {
  const auto& d = sj::kRestDirections[size_t(j)];
  return Vector3d(d[0], d[1], d[2]);
}
bool is_multi_child(int j) { return j == sj::kPelvis || j == sj::kSpine3; }

// A frame whose y axis is `up` and whose x axis is `across` made orthogonal to it.
Matrix3d frame_from(const Vector3d& up, const Vector3d& across, const Matrix3d& fallback) {
  if (up.norm() < 1e-11) return fallback;
  Vector3d y = up.normalized();
  Vector3d x = across - across.dot(y) * y;
  if (x.norm() < 1e-11) return fallback;
  x.normalize();
  Matrix3d F;
  F.col(0) = x;
  F.col(1) = y;
  F.col(2) = x.cross(y);
  return F;
}

// Global frames of the pelvis (up: spine1, across: the hips) and spine3 (up: neck, across: the collars).
Matrix3d full_frame(const JointPositions& p, int t, int j, const Matrix3d& fallback) {
  if (j == sj::kPelvis)
    return frame_from(joint_position(p, t, sj::kSpine1) - joint_position(p, t, 0), joint_position(p, t, sj::kLeftHip) - joint_position(p, t, sj::kRightHip), fallback);
  return frame_from(joint_position(p, t, sj::kNeck) - joint_position(p, t, sj::kSpine3), joint_position(p, t, sj::kLeftCollar) - joint_position(p, t, sj::kRightCollar), fallback);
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

void check_joints(const JointPositions& p, const char* what) {
  if (p.joints != sj::kJoints) throw Error(std::string(what) + ": 22 joints expected, got " + std::to_string(p.joints));
  if (p.frames < 1) throw Error(std::string(what) + ": empty motion");
}
}  // namespace

bool has_rotation(int j) { return is_multi_child(j) || single_child(j) >= 0; }

int single_child(int j) {
  if (is_multi_child(j)) return -1;
  for (int k = 1; k < sj::kJoints; ++k)
    if (sj::kParents[size_t(k)] == j) return k;
  return -1;
}

BodyProportions estimate_proportions(const JointPositions& p) {
  check_joints(p, "skeleton proportions");
  const int T = p.frames;
  BodyProportions b;
  std::array<Vector3d, sj::kJoints> mean_local;
  for (auto& v : mean_local) v.setZero();
  std::vector<double> lengths(static_cast<size_t>(T));
  Matrix3d f0 = Matrix3d::Identity(), f9 = Matrix3d::Identity();
  for (int t = 0; t < T; ++t) {
    f0 = full_frame(p, t, sj::kPelvis, f0);
    f9 = full_frame(p, t, sj::kSpine3, f9);
    for (int k = 1; k < sj::kJoints; ++k) {
      const int a = sj::kParents[size_t(k)];
      if (a == sj::kPelvis) mean_local[size_t(k)] += f0.transpose() * (joint_position(p, t, k) - joint_position(p, t, a));
      if (a == sj::kSpine3) mean_local[size_t(k)] += f9.transpose() * (joint_position(p, t, k) - joint_position(p, t, a));
    }
  }
  for (int k = 1; k < sj::kJoints; ++k) {
    const int a = sj::kParents[size_t(k)];
    for (int t = 0; t < T; ++t) lengths[size_t(t)] = (joint_position(p, t, k) - joint_position(p, t, a)).norm();
    std::nth_element(lengths.begin(), lengths.begin() + T / 2, lengths.end());
    const double median = lengths[size_t(T / 2)];
    Vector3d dir = is_multi_child(a) && mean_local[size_t(k)].norm() > 1e-9 ? Vector3d(mean_local[size_t(k)].normalized())
                                                                            : rest_direction(k);
    b.offsets[size_t(k)] = dir * median;
  }
  return b;
}

BodyPose swing_pose(const JointPositions& p, const BodyProportions& body) {
  check_joints(p, "skeleton pose");
  const int T = p.frames;
  BodyPose pose;
  pose.body = body;
  pose.fps = p.fps;
  pose.root.resize(size_t(T));
  pose.local.resize(size_t(T));
  std::array<Matrix3d, sj::kJoints> prev;
  for (int t = 0; t < T; ++t) {
    std::array<Matrix3d, sj::kJoints> F;
    for (int j = 0; j < sj::kJoints; ++j) {
      const int par = sj::kParents[size_t(j)];
      const Matrix3d Fp = par < 0 ? Matrix3d::Identity() : F[size_t(par)];
      const Matrix3d fallback = t > 0 ? prev[size_t(j)] : Fp;
      const int k = single_child(j);
      if (is_multi_child(j)) {
        F[size_t(j)] = full_frame(p, t, j, fallback);
      } else if (k < 0) {
        F[size_t(j)] = Fp;  // leaf: no rotation of its own
      } else {
        const Vector3d from = Fp * body.offsets[size_t(k)], to = joint_position(p, t, k) - joint_position(p, t, j);
        F[size_t(j)] = from.norm() < 1e-11 || to.norm() < 1e-11 ? Fp
                                                                : Matrix3d(Quaterniond::FromTwoVectors(from, to).toRotationMatrix() * Fp);
      }
      pose.local[size_t(t)][size_t(j)] = Quaterniond(par < 0 ? F[0] : Matrix3d(Fp.transpose() * F[size_t(j)])).normalized();
    }
    prev = F;
    pose.root[size_t(t)] = joint_position(p, t, sj::kPelvis);
  }
  return pose;
}

JointPositions pose_joints(const BodyPose& pose) {
  const int T = pose.frames();
  JointPositions out = JointPositions::zeros(T, sj::kJoints, pose.fps);
  for (int t = 0; t < T; ++t) {
    std::array<Quaterniond, sj::kJoints> R;
    std::array<Vector3d, sj::kJoints> P;
    for (int j = 0; j < sj::kJoints; ++j) {
      const int par = sj::kParents[size_t(j)];
      R[size_t(j)] = par < 0 ? pose.local[size_t(t)][0] : R[size_t(par)] * pose.local[size_t(t)][size_t(j)];
      P[size_t(j)] = par < 0 ? pose.root[size_t(t)] : Vector3d(P[size_t(par)] + R[size_t(par)] * pose.body.offsets[size_t(j)]);
      for (int c = 0; c < 3; ++c) out.at(t, j)[c] = float(P[size_t(j)][c]);
    }
  }
  return out;
}

BvhClip pose_to_bvh(const BodyPose& pose) {
  const int T = pose.frames();
  if (T < 1) throw Error("BVH export: empty motion");
  BvhClip clip;
  clip.frame_time = 1.0 / pose.fps;
  clip.frames = T;
  std::vector<int> bvh_index(sj::kJoints);
  for (int j = 0; j < sj::kJoints; ++j) {
    SkeletonJoint J;
    J.name = std::string(sj::kNames[size_t(j)]);
    J.parent = j == 0 ? -1 : bvh_index[size_t(sj::kParents[size_t(j)])];
    for (int c = 0; c < 3; ++c) J.offset[size_t(c)] = j == 0 ? 0.0 : pose.body.offsets[size_t(j)][c] * kCm;
    if (j == 0) J.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
    J.channels.insert(J.channels.end(), {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation});
    bvh_index[size_t(j)] = int(clip.skeleton.joints.size());
    clip.skeleton.joints.push_back(J);
    if (!has_rotation(j)) {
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
    const Vector3d root = pose.root[size_t(t)] * kCm;
    *v++ = root.x(), *v++ = root.y(), *v++ = root.z();
    for (int j = 0; j < sj::kJoints; ++j) {
      const Vector3d e = euler_zxy(pose.local[size_t(t)][size_t(j)].toRotationMatrix(), prev[size_t(j)]);
      prev[size_t(j)] = e;
      *v++ = e[0], *v++ = e[1], *v++ = e[2];
    }
  }
  return clip;
}

}  // namespace maskctl
