#pragma once
// A general articulated skeleton as BVH describes it: any hierarchy, End Sites, any channel
// set and Euler order per joint.
#include <array>
#include <string>
#include <vector>

namespace maskctl {

enum class Channel { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

struct SkeletonJoint {
  std::string name;
  int parent = -1;                       // -1 for a root
  std::array<double, 3> offset{0, 0, 0};  // in the file's units
  std::vector<Channel> channels;          // order as in the file (rotation order = this order)
  bool end_site = false;
};

struct Skeleton {
  std::vector<SkeletonJoint> joints;  // parents precede children
  int channel_count() const;
  int find(const std::string& name) const;  // -1 when absent
};

// Channel values for all frames of one skeleton: frames * channel_count() doubles, in file
// order (degrees for rotations).
struct BvhClip {
  std::string source;  // the file it was read from, for messages ("" when built in memory)
  Skeleton skeleton;
  double frame_time = 1.0 / 30.0;
  int frames = 0;
  std::vector<double> values;
};

}  // namespace maskctl
