#include <iostream>

#include "commands.hpp"
#include "maskctl/core/file_extension.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/joints_plausibility.hpp"

namespace maskctl::cli {

JointPositions read_motion_input(const std::string& path) {
  RetargetReport retarget;
  JointPositions j = read_motion_file(path, &retarget);
  for (const auto& w : retarget.warnings) std::cerr << "maskctl: warning: " << path << ": " << w << "\n";
  // A BVH's units and axis were chosen by the retarget above; a .npy is taken as it is.
  if (lower_extension(path) != ".bvh") warn_if_implausible(path, j);
  return j;
}

void warn_if_implausible(const std::string& path, const JointPositions& j) {
  for (const auto& w : joints_plausibility_warnings(j)) std::cerr << "maskctl: warning: " << path << ": " << w << "\n";
}

}  // namespace maskctl::cli
