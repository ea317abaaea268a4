#include "maskctl/skeleton/fit_residual_bound.hpp"

#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/joint_position.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl {
namespace {

struct RigidPair {
  int a, b;
  double length;
  bool exact;  // the fit keeps the pair exactly `length` apart; otherwise at most that far (a chain's reach)
};

std::vector<int> to_root(int j) {
  std::vector<int> up;
  for (; j >= 0; j = smpl22::kParents[size_t(j)]) up.push_back(j);
  return up;
}

// Every bone and every pair of children of one full frame (the pelvis's, spine3's) keep their
// distance; any other two joints are at most the length of the path between them apart, where a
// path that turns at a full frame crosses it by its children's distance, not by two bones.
std::vector<RigidPair> rigid_pairs(const BodyProportions& body) {
  std::vector<RigidPair> pairs;
  for (int a = 0; a < smpl22::kJoints; ++a)
    for (int b = a + 1; b < smpl22::kJoints; ++b) {
      const std::vector<int> ua = to_root(a), ub = to_root(b);
      size_t ia = ua.size(), ib = ub.size();  // walk down from the root while the two paths agree
      while (ia > 0 && ib > 0 && ua[ia - 1] == ub[ib - 1]) --ia, --ib;
      // ua[0..ia) and ub[0..ib) are the joints below the lowest common ancestor on each side.
      double reach = 0;
      for (size_t k = 0; k < ia; ++k) reach += body.bone_length(ua[k]);
      for (size_t k = 0; k < ib; ++k) reach += body.bone_length(ub[k]);
      if (ia > 0 && ib > 0) {  // the path turns at the ancestor: cross it between its two children
        const int ca = ua[ia - 1], cb = ub[ib - 1];
        reach += (body.offsets[size_t(ca)] - body.offsets[size_t(cb)]).norm() - body.bone_length(ca) - body.bone_length(cb);
      }
      const bool bone = ia + ib == 1;
      const bool siblings = ia == 1 && ib == 1;
      pairs.push_back({b, a, reach, bone || siblings});
    }
  return pairs;
}

}  // namespace

FitResidualBound fit_residual_bound(const JointPositions& targets, const BodyProportions& body) {
  if (targets.joints != smpl22::kJoints)
    throw Error("fit residual bound: expected 22 joints, got " + std::to_string(targets.joints));
  FitResidualBound out;
  for (const RigidPair& p : rigid_pairs(body)) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    for (int t = 0; t < targets.frames; ++t) {
      const double d = (joint_position(targets, t, p.a) - joint_position(targets, t, p.b)).norm();
      lo = std::min(lo, d), hi = std::max(hi, d);
      const double half_gap = (p.exact ? std::abs(d - p.length) : std::max(0.0, d - p.length)) / 2;
      if (half_gap > out.max_m) out.max_m = half_gap, out.frame = t, out.joint = p.a, out.other = p.b;
    }
    if (targets.frames > 0 && p.exact) out.any_lengths_m = std::max(out.any_lengths_m, (hi - lo) / 4);
  }
  return out;
}

}  // namespace maskctl
