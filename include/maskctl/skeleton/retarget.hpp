#pragma once
// A retarget map (a YAML data file) takes a source skeleton's joint positions to the 22-joint
// SMPL layout: which source joint (or blend of two) stands for each SMPL joint, the source's
// units and up axis. See models/retarget/bandai_namco.yaml for a worked example.
#include <array>
#include <filesystem>
#include <string>

#include "maskctl/skeleton/motion.hpp"
#include "maskctl/skeleton/skeleton.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl {

struct RetargetSource {
  std::string a;       // source joint name
  std::string b;       // optional second joint: position = (1-t) a + t b
  double t = 0.0;
};

struct RetargetMap {
  std::string name;
  double units_per_metre = 1.0;  // 100 for centimetres
  char up_axis = 'y';            // 'y' or 'z' (source), converted to Y up
  std::array<RetargetSource, smpl22::kJoints> joints;
};

RetargetMap parse_retarget_map(const std::string& yaml_text, const std::string& name);
RetargetMap read_retarget_map(const std::filesystem::path& path);
// The Bandai Namco map shipped in the binary (same content as models/retarget/bandai_namco.yaml),
// so `maskctl convert` works without a map file.
const RetargetMap& bandai_namco_map();
// The identity map for the SMPL-22 skeleton maskctl's own BVH export writes (cm, Y up), so
// exported motion converts back without a map file.
const RetargetMap& smpl22_export_map();
// The built-in map whose joints the skeleton has: SMPL-22 export names, else Bandai Namco.
const RetargetMap& builtin_map_for(const Skeleton& skeleton);

// Source positions (all joints of `skeleton`, file units) -> SMPL-22, metres, Y up.
// Throws naming the missing joint when the skeleton lacks one the map needs.
JointPositions apply_retarget(const RetargetMap& map, const Skeleton& skeleton, const JointPositions& source);

}  // namespace maskctl
