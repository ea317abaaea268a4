// Reads a BVH clip from any rig maskctl has a retarget map for, turns it into SMPL-22 joint
// positions (metres, Y up, 20 fps) and writes them as a [T, 22, 3] .npy.
//   bvh_to_joints CLIP.bvh OUT.npy
#include <cmath>
#include <exception>
#include <iostream>

#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/motion_export.hpp"
#include "maskctl/skeleton/retarget.hpp"
#include "maskctl/skeleton/smpl22.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: bvh_to_joints CLIP.bvh OUT.npy\n";
    return 2;
  }
  try {
    maskctl::BvhClip clip = maskctl::read_bvh(argv[1]);
    const maskctl::RetargetMap& map = maskctl::builtin_map_for(clip.skeleton);
    maskctl::JointPositions joints = maskctl::bvh_to_smpl22(clip, map);
    maskctl::write_joints_npy(argv[2], joints);
    // How far the pelvis travelled on the ground, so a reader sees the clip made sense.
    const float* first = joints.at(0, 0);
    const float* last = joints.at(joints.frames - 1, 0);
    std::cout << argv[1] << ": " << clip.skeleton.joints.size() << " BVH joints, " << joints.frames << " frames at "
              << joints.fps << " fps -> " << argv[2] << " [" << joints.frames << ", " << joints.joints << ", 3]; pelvis moved "
              << std::hypot(last[0] - first[0], last[2] - first[2]) << " m on the ground\n";
  } catch (const std::exception& e) {
    std::cerr << "bvh_to_joints: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
