#pragma once
// The 22-joint SMPL body layout HumanML3D uses (METHOD.md section 1.1).
#include <array>
#include <string_view>

namespace maskctl::smpl22 {

inline constexpr int kJoints = 22;
enum Joint : int {
  kPelvis = 0, kLeftHip, kRightHip, kSpine1, kLeftKnee, kRightKnee, kSpine2, kLeftAnkle,
  kRightAnkle, kSpine3, kLeftFoot, kRightFoot, kNeck, kLeftCollar, kRightCollar, kHead,
  kLeftShoulder, kRightShoulder, kLeftElbow, kRightElbow, kLeftWrist, kRightWrist
};

inline constexpr std::array<std::string_view, kJoints> kNames = {
    "pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2", "left_ankle",
    "right_ankle", "spine3", "left_foot", "right_foot", "neck", "left_collar", "right_collar", "head",
    "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist"};

inline constexpr std::array<int, kJoints> kParents = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7,
                                                      8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};

// Rest-pose bone directions: +x = body's left, +y = up, +z = forward.
inline constexpr std::array<std::array<float, 3>, kJoints> kRestDirections = {{
    {0, 0, 0}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, -1, 0}, {0, 1, 0}, {0, -1, 0},
    {0, -1, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {-1, 0, 0}, {0, 0, 1},
    {0, -1, 0}, {0, -1, 0}, {0, -1, 0}, {0, -1, 0}, {0, -1, 0}, {0, -1, 0}}};

// Kinematic chains (METHOD.md 1.1): right leg, left leg, spine, right arm, left arm.
inline constexpr std::array<std::array<int, 6>, 5> kChains = {{{0, 2, 5, 8, 11, -1},
                                                               {0, 1, 4, 7, 10, -1},
                                                               {0, 3, 6, 9, 12, 15},
                                                               {9, 14, 17, 19, 21, -1},
                                                               {9, 13, 16, 18, 20, -1}}};

// Mirror partner of each joint (left <-> right).
inline constexpr std::array<int, kJoints> kMirror = {0,  2,  1,  3,  5,  4,  6,  8,  7,  9,  11,
                                                     10, 12, 14, 13, 15, 17, 16, 19, 18, 21, 20};

// Index of a joint name, or -1.
int index_of(std::string_view name);

}  // namespace maskctl::smpl22
