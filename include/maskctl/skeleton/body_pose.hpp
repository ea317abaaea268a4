#pragma once
// A motion on a fixed 22-joint skeleton: bone offsets that never change, a root path and one
// rotation per joint and frame. Joint positions and BVH both come from it, so the two agree by
// construction. `swing_pose` solves the rotations from positions in closed form (the pelvis and
// spine3 take full frames from their children, every other joint the shortest swing from its
// parent); the Ceres skeleton fit (skeleton_fit.hpp) starts from it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "maskctl/skeleton/motion.hpp"
#include "maskctl/skeleton/skeleton.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl {

// Each joint's offset from its parent in the parent's rest frame (metres; +x the body's left,
// +y up, +z forward). offsets[0] is unused.
struct BodyProportions {
  std::array<Eigen::Vector3d, smpl22::kJoints> offsets;
  BodyProportions() {
    for (auto& o : offsets) o.setZero();
  }
  double bone_length(int j) const { return offsets[size_t(j)].norm(); }
};

struct BodyPose {
  BodyProportions body;
  float fps = kMotionFps;
  std::vector<Eigen::Vector3d> root;                                   // [T] pelvis position
  std::vector<std::array<Eigen::Quaterniond, smpl22::kJoints>> local;  // [T][22] rotation relative to the parent (pelvis: global)
  int frames() const { return int(root.size()); }
};

// Joints whose rotation moves a child (17 of 22); the rest (feet, head, wrists) are leaves.
bool has_rotation(int joint);
// The one child whose bone a single-child joint turns (-1 for the pelvis, spine3 and leaves).
int single_child(int joint);

// Proportions of one motion: for bones of a chain the median length along the rest direction;
// for the children of the pelvis and spine3, the mean offset seen in their parent's frame.
BodyProportions estimate_proportions(const JointPositions& joints);
// The closed-form pose on `body` (shortest swings, frame-to-frame fallbacks where a bone is 0).
BodyPose swing_pose(const JointPositions& joints, const BodyProportions& body);

// Forward kinematics of the pose: [T,22,3] in metres.
JointPositions pose_joints(const BodyPose& pose);
// The pose as BVH: offsets in centimetres, root translation + ZXY Euler angles per joint chosen
// frame to frame to stay continuous, End Sites on the leaves.
BvhClip pose_to_bvh(const BodyPose& pose);

}  // namespace maskctl
