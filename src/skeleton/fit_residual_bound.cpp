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
};

// Every bone, plus the sibling pairs of the two joints whose children hang on one full frame.
std::vector<RigidPair> rigid_pairs(const BodyProportions& body) {
  std::vector<RigidPair> pairs;
  for (int j = 1; j < smpl22::kJoints; ++j) pairs.push_back({j, smpl22::kParents[size_t(j)], body.bone_length(j)});
  for (int frame_joint : {int(smpl22::kPelvis), int(smpl22::kSpine3)}) {
    std::vector<int> children;
    for (int j = 1; j < smpl22::kJoints; ++j)
      if (smpl22::kParents[size_t(j)] == frame_joint) children.push_back(j);
    for (size_t i = 0; i < children.size(); ++i)
      for (size_t k = i + 1; k < children.size(); ++k)
        pairs.push_back({children[i], children[k], (body.offsets[size_t(children[i])] - body.offsets[size_t(children[k])]).norm()});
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
      const double half_gap = std::abs(d - p.length) / 2;
      if (half_gap > out.max_m) out.max_m = half_gap, out.frame = t, out.joint = p.a, out.other = p.b;
    }
    if (targets.frames > 0) out.any_lengths_m = std::max(out.any_lengths_m, (hi - lo) / 4);
  }
  return out;
}

}  // namespace maskctl
