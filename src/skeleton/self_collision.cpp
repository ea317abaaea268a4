#include "maskctl/skeleton/self_collision.hpp"

#include <Eigen/Geometry>
#include <algorithm>

#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/joint_position.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::skeleton {
using namespace smpl22;

const std::vector<BodyCapsule>& self_collision_capsules() {
  static const std::vector<BodyCapsule> c = {
      {kLeftHip, kLeftKnee, 0.045},        {kRightHip, kRightKnee, 0.045},     {kLeftKnee, kLeftAnkle, 0.035},
      {kRightKnee, kRightAnkle, 0.035},    {kLeftAnkle, kLeftFoot, 0.03},      {kRightAnkle, kRightFoot, 0.03},
      {kPelvis, kSpine1, 0.07},            {kSpine1, kSpine2, 0.07},           {kSpine2, kSpine3, 0.07},
      {kSpine3, kNeck, 0.04},              {kNeck, kHead, 0.07},               {kLeftShoulder, kLeftElbow, 0.035},
      {kRightShoulder, kRightElbow, 0.035}, {kLeftElbow, kLeftWrist, 0.03},    {kRightElbow, kRightWrist, 0.03}};
  return c;
}

namespace {

// Bones between two joints along the skeleton tree.
int tree_distance(int a, int b) {
  std::array<int, kJoints> depth_a{};
  depth_a.fill(-1);
  for (int j = a, d = 0; j >= 0; j = kParents[size_t(j)], ++d) depth_a[size_t(j)] = d;
  for (int j = b, d = 0; j >= 0; j = kParents[size_t(j)], ++d)
    if (depth_a[size_t(j)] >= 0) return d + depth_a[size_t(j)];
  return 1 << 20;
}

}  // namespace

const std::vector<std::array<int, 2>>& self_collision_pairs() {
  static const std::vector<std::array<int, 2>> pairs = [] {
    const auto& c = self_collision_capsules();
    std::vector<std::array<int, 2>> p;
    for (int i = 0; i < int(c.size()); ++i)
      for (int k = i + 1; k < int(c.size()); ++k) {
        int near = 1 << 20;
        for (int a : {c[size_t(i)].from, c[size_t(i)].to})
          for (int b : {c[size_t(k)].from, c[size_t(k)].to}) near = std::min(near, tree_distance(a, b));
        if (near > 3) p.push_back({i, k});
      }
    return p;
  }();
  return pairs;
}

double segment_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double eps = 1e-12;
  double s = 0, t = 0;
  if (a <= eps && e <= eps) return r.norm();
  if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > eps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) t = 0, s = std::clamp(-c / a, 0.0, 1.0);
      else if (t > 1) t = 1, s = std::clamp((b - c) / a, 0.0, 1.0);
    }
  }
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

double max_self_penetration(const JointPositions& j) {
  if (j.joints != kJoints) throw Error("self penetration: 22-joint motion expected");
  const auto& c = self_collision_capsules();
  double worst = 0;
  for (int t = 0; t < j.frames; ++t)
    for (const auto& [a, b] : self_collision_pairs()) {
      const BodyCapsule &ca = c[size_t(a)], &cb = c[size_t(b)];
      const double d = segment_distance(joint_position(j, t, ca.from), joint_position(j, t, ca.to), joint_position(j, t, cb.from),
                                        joint_position(j, t, cb.to));
      worst = std::max(worst, ca.radius + cb.radius - d);
    }
  return worst;
}

}  // namespace maskctl::skeleton
