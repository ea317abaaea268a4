#pragma once
// A retarget map (a YAML data file) takes a source skeleton's joint positions to the 22-joint
// SMPL layout: which source joint (or blend of two, or the first of several that exists) stands
// for each SMPL joint, the source's units and up axis (each may be `auto`: detected from the
// hip height and the body's direction). Built in, picked by joint names: maskctl's own export,
// Bandai Namco, Mixamo, CMU, Biovision/MotionBuilder and SMPL (models/retarget/*.yaml);
// docs/retarget.md shows how to write one. Joint names match exactly, else ignoring case and
// any namespace prefix ("mixamorig:Hips", "Character1|Hips").
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "maskctl/skeleton/motion.hpp"
#include "maskctl/skeleton/skeleton.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl {

struct RetargetSource {
  std::string a;       // source joint name
  std::string b;       // optional second joint: position = (1-t) a + t b
  double t = 0.0;
  std::vector<std::string> fallbacks;  // used in order when `a` is absent (a YAML list: first that exists)
};

struct RetargetMap {
  std::string name;
  double units_per_metre = 1.0;  // 100 for centimetres
  bool auto_units = false;       // `units_per_metre: auto`: the unit giving a hip height nearest 0.95 m
  char up_axis = 'y';            // 'y' or 'z' (source), converted to Y up
  bool auto_up = false;          // `up_axis: auto`: the axis the pelvis-to-head direction follows
  std::vector<std::string> notes;  // how joints the rig lacks are filled, for the convert summary
  std::array<RetargetSource, smpl22::kJoints> joints;
};

// What one conversion used and noticed (the convert summary prints it).
struct RetargetReport {
  std::string map;
  double units_per_metre = 1;
  std::string unit_name;  // "centimetres", ...
  char up_axis = 'y';
  bool units_detected = false, up_detected = false;
  double hip_height_m = 0;  // pelvis above the lowest foot joint, first frame
  std::vector<std::string> notes, warnings;
};

RetargetMap parse_retarget_map(const std::string& yaml_text, const std::string& name);
RetargetMap read_retarget_map(const std::filesystem::path& path);
// The Bandai Namco map shipped in the binary (same content as models/retarget/bandai_namco.yaml),
// so `maskctl convert` works without a map file.
const RetargetMap& bandai_namco_map();
// The identity map for the SMPL-22 skeleton maskctl's own BVH export writes (cm, Y up), so
// exported motion converts back without a map file.
const RetargetMap& smpl22_export_map();
// Every built-in map, in the order detection tries them.
const std::vector<RetargetMap>& builtin_maps();
// The source joint names `map` needs that `skeleton` lacks (empty: the map fits).
std::vector<std::string> missing_joints(const RetargetMap& map, const Skeleton& skeleton);
// The first built-in map the skeleton has every joint of. When none fits, throws one error naming
// the skeleton's root and first joints, the closest map and what it misses, and docs/retarget.md.
// `source` names the file in that message.
const RetargetMap& builtin_map_for(const Skeleton& skeleton, const std::string& source = "");
// Index of the joint a map's name stands for: exact, else ignoring case and namespace prefixes; -1.
int find_source_joint(const Skeleton& skeleton, const std::string& name);

// Source positions (all joints of `skeleton`, file units) -> SMPL-22, metres, Y up.
// Throws naming the missing joint when the skeleton lacks one the map needs.
JointPositions apply_retarget(const RetargetMap& map, const Skeleton& skeleton, const JointPositions& source,
                              RetargetReport* report = nullptr);

}  // namespace maskctl
