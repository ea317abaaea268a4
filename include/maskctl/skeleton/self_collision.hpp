#pragma once
// Self-collision of an SMPL-22 body: the limbs, torso and head as capsules around their bones, and
// how deep any two that are not neighbours in the skeleton sink into each other. The radii are
// slimmer than the scene-collision capsules (goals/capsule_clearance.hpp capsule_points): they are
// sized so that real capture (the Bandai Namco clips, tests/test_self_collision.cpp) stays within
// about a centimetre, because a hand on a hip or knees together are contact, not a collision.
#include <Eigen/Core>

#include <array>
#include <vector>

#include "maskctl/skeleton/motion.hpp"

namespace maskctl::skeleton {

struct BodyCapsule {
  int from = 0, to = 0;  // SMPL-22 joints at the ends of the axis
  double radius = 0;     // m
};

// Thighs, shins, feet, pelvis-to-chest, neck, head, upper arms and forearms (15 capsules). The
// hips, collars and shoulders, short bones inside the torso, have none.
const std::vector<BodyCapsule>& self_collision_capsules();

// Index pairs into self_collision_capsules() that are checked: those whose ends are more than
// two bones apart in the skeleton (a thigh and the other thigh meet at the pelvis and are skipped;
// a forearm and the chest, or the two shins, are checked).
const std::vector<std::array<int, 2>>& self_collision_pairs();

// Closest distance between segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision
// Detection 5.1.9).
double segment_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2, const Eigen::Vector3d& q2);

// Deepest interpenetration of any checked pair over all frames, max(0, r_a + r_b - distance), m.
double max_self_penetration(const JointPositions& joints);

}  // namespace maskctl::skeleton
