#pragma once
// Forward kinematics of a BVH clip: global positions of every joint (End Sites included),
// in the file's units and axes. Translation channels replace the OFFSET where present; the
// rotation is the product of the rotation channels in file order (intrinsic).
#include "maskctl/skeleton/motion.hpp"
#include "maskctl/skeleton/skeleton.hpp"

namespace maskctl {

JointPositions forward_kinematics(const BvhClip& clip);

}  // namespace maskctl
