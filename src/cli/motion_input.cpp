#include <iostream>

#include "commands.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"

namespace maskctl::cli {

JointPositions read_motion_input(const std::string& path) {
  RetargetReport retarget;
  JointPositions j = read_motion_file(path, &retarget);
  for (const auto& w : retarget.warnings) std::cerr << "maskctl: warning: " << path << ": " << w << "\n";
  return j;
}

}  // namespace maskctl::cli
