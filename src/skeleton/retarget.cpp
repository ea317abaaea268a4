#include <yaml-cpp/yaml.h>

#include "maskctl/skeleton/retarget.hpp"

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/yaml_util.hpp"

namespace maskctl {

extern const char* const kBandaiNamcoMapYaml;  // generated from models/retarget/bandai_namco.yaml

static RetargetMap parse_retarget_map_impl(const std::string& text, const std::string& file) {
  YAML::Node root = yaml::load(text, file);
  yaml::check_keys(file, root, {"name", "units_per_metre", "up_axis", "joints"}, "retarget map");
  RetargetMap m;
  if (root["name"]) m.name = yaml::string(file, root["name"], "name");
  if (root["units_per_metre"]) {
    m.units_per_metre = yaml::number(file, root["units_per_metre"], "units_per_metre");
    if (!(m.units_per_metre > 0))
      throw Error(yaml::where(file, root["units_per_metre"], "units_per_metre"), "units_per_metre must be > 0");
  }
  if (root["up_axis"]) {
    std::string up = yaml::string(file, root["up_axis"], "up_axis");
    if (up != "y" && up != "z")
      throw Error(yaml::where(file, root["up_axis"], "up_axis"), "up_axis must be 'y' or 'z', found '" + up + "'");
    m.up_axis = up[0];
  }
  YAML::Node joints = yaml::require(file, root, "joints");
  std::vector<std::string> names(smpl22::kNames.begin(), smpl22::kNames.end());
  yaml::check_keys(file, joints, names, "joints");
  for (int j = 0; j < smpl22::kJoints; ++j) {
    std::string jn(smpl22::kNames[size_t(j)]);
    YAML::Node n = joints[jn];
    if (!n) throw Error(yaml::where(file, joints, jn), "joints: no source given for SMPL joint '" + jn + "'");
    RetargetSource s;
    if (n.IsScalar()) {
      s.a = n.Scalar();
    } else {
      yaml::check_keys(file, n, {"between", "t"}, "joint " + jn);
      YAML::Node bt = yaml::require(file, n, "between");
      if (!bt.IsSequence() || bt.size() != 2)
        throw Error(yaml::where(file, bt, "between"), "'between' expects two joint names");
      s.a = yaml::string(file, bt[0], "between");
      s.b = yaml::string(file, bt[1], "between");
      s.t = n["t"] ? yaml::number(file, n["t"], "t") : 0.5;
      if (s.t < 0 || s.t > 1) throw Error(yaml::where(file, n["t"], "t"), "t must lie in [0, 1]");
    }
    m.joints[size_t(j)] = s;
  }
  return m;
}

RetargetMap read_retarget_map(const std::filesystem::path& path) {
  return parse_retarget_map(read_text_file(path), path.string());
}

const RetargetMap& bandai_namco_map() {
  static const RetargetMap m = parse_retarget_map(kBandaiNamcoMapYaml, "<built-in bandai_namco.yaml>");
  return m;
}

const RetargetMap& smpl22_export_map() {
  static const RetargetMap m = [] {
    RetargetMap r;
    r.name = "smpl22-export";
    r.units_per_metre = 100.0;
    r.up_axis = 'y';
    for (int j = 0; j < smpl22::kJoints; ++j) r.joints[size_t(j)].a = std::string(smpl22::kNames[size_t(j)]);
    return r;
  }();
  return m;
}

const RetargetMap& builtin_map_for(const Skeleton& sk) {
  for (int j = 0; j < smpl22::kJoints; ++j)
    if (sk.find(std::string(smpl22::kNames[size_t(j)])) < 0) return bandai_namco_map();
  return smpl22_export_map();
}

JointPositions apply_retarget(const RetargetMap& map, const Skeleton& sk, const JointPositions& src) {
  std::array<int, smpl22::kJoints> ia{}, ib{};
  for (int j = 0; j < smpl22::kJoints; ++j) {
    const auto& s = map.joints[size_t(j)];
    ia[size_t(j)] = sk.find(s.a);
    ib[size_t(j)] = s.b.empty() ? ia[size_t(j)] : sk.find(s.b);
    for (const auto* nm : {&s.a, &s.b}) {
      if (!nm->empty() && sk.find(*nm) < 0)
        throw Error("retarget map '" + map.name + "': source skeleton has no joint '" + *nm + "' (needed for " +
                    std::string(smpl22::kNames[size_t(j)]) + ")");
    }
  }
  JointPositions out = JointPositions::zeros(src.frames, smpl22::kJoints, src.fps);
  const float k = float(1.0 / map.units_per_metre);
  for (int t = 0; t < src.frames; ++t)
    for (int j = 0; j < smpl22::kJoints; ++j) {
      const float* a = src.at(t, ia[size_t(j)]);
      const float* b = src.at(t, ib[size_t(j)]);
      float w = float(map.joints[size_t(j)].t);
      float p[3];
      for (int c = 0; c < 3; ++c) p[c] = ((1 - w) * a[c] + w * b[c]) * k;
      float* o = out.at(t, j);
      if (map.up_axis == 'y') {
        o[0] = p[0], o[1] = p[1], o[2] = p[2];
      } else {  // Z up, right-handed: (x, y, z) -> (x, z, -y)
        o[0] = p[0], o[1] = p[2], o[2] = -p[1];
      }
    }
  return out;
}

RetargetMap parse_retarget_map(const std::string& text, const std::string& file) {
  try {
    return parse_retarget_map_impl(text, file);
  } catch (const YAML::Exception& e) {
    throw Error({file, e.mark.line + 1, e.mark.column + 1}, "YAML: " + e.msg);
  }
}

}  // namespace maskctl
