#pragma once
// One joint of one frame as an Eigen vector (double), for code that does geometry on joints.
#include <Eigen/Core>

#include "maskctl/skeleton/motion.hpp"

namespace maskctl {

inline Eigen::Vector3d joint_position(const JointPositions& p, int t, int j) {
  const float* a = p.at(t, j);
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

}  // namespace maskctl
