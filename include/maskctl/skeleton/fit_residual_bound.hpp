#pragma once
// How close any fixed-skeleton fit can come to a motion whose bones change length (issue 17).
// A fitted parent p and child c sit |offset_c| apart on every frame; the targets sit d_t apart.
// By the triangle inequality |d_t - L| <= |x_c - y_c| + |x_p - y_p|, so one of the two fitted
// joints is at least |d_t - L| / 2 from its target, whatever the rotations. The same holds for
// every pair of joints that one rigid frame carries (the pelvis and its three children, spine3
// and its three), and as an inequality for any other two joints, which a fit can hold no farther
// apart than the chain between them reaches. The largest such half-gap is a lower bound on the fit's max residual: where the
// fit reads close to it, what is left is the network's bones, not the solver.
#include "maskctl/skeleton/body_pose.hpp"
#include "maskctl/skeleton/motion.hpp"

namespace maskctl {

struct FitResidualBound {
  double max_m = 0;      // lower bound on the max residual of a fit on the given bone lengths
  int frame = 0;         // where it is reached
  int joint = 0, other = 0;  // the pair (a bone, two joints of a rigid frame, or a chain's two ends)
  // Lower bound for a fit free to pick every length (the range of a rigid pair's distances / 4):
  // what choosing other fixed lengths could still win.
  double any_lengths_m = 0;
};

// `targets` [T,22,3] are what the fit is asked to reach (the locked targets when the foot lock
// runs); `body` the fit's offsets. Throws maskctl::Error on a motion that is not 22 joints.
FitResidualBound fit_residual_bound(const JointPositions& targets, const BodyProportions& body);

}  // namespace maskctl
