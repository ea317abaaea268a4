#include <yaml-cpp/yaml.h>

#include "maskctl/goals/goal_spec.hpp"

#include <numeric>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/core/printed.hpp"
#include "maskctl/core/yaml_util.hpp"
#include "maskctl/goals/physical_limits.hpp"
#include "maskctl/goals/simple_polygon.hpp"
#include "maskctl/skeleton/motion.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::goals {
namespace fs = std::filesystem;

const char* type_name(GoalType t) {
  switch (t) {
    case GoalType::kObstacle: return "obstacle";
    case GoalType::kRegionBox:
    case GoalType::kRegionPolygon: return "region";
    case GoalType::kJointHeight: return "joint_height";
    case GoalType::kUnderCeiling: return "under_ceiling";
    case GoalType::kWaypoint: return "waypoint";
    case GoalType::kTrajectory: return "trajectory";
    case GoalType::kGroundContact: return "ground_contact";
    case GoalType::kFootSkating: return "foot_skating";
    case GoalType::kSelfCollision: return "self_collision";
    case GoalType::kSpeedLimit: return "speed_limit";
    case GoalType::kAccelerationLimit: return "acceleration_limit";
  }
  return "?";
}

bool GoalSpec::needs_scene() const {
  for (const auto& g : goals)
    if (g.type == GoalType::kObstacle || g.type == GoalType::kUnderCeiling) return true;
  return false;
}

namespace {
const std::vector<std::string> kTypes = {"obstacle", "region", "joint_height", "head_height", "under_ceiling", "waypoint", "trajectory", "ground_contact",
                                         "foot_skating", "self_collision", "speed_limit", "acceleration_limit"};
const std::vector<std::string> kTop = {"prompt", "length", "seconds", "scene", "goals", "description"};
const std::vector<std::string> kGoalKeys = {"type", "name", "weight", "tolerance", "joint", "joints", "frames", "frame", "seconds",
                                            "time", "op", "value", "margin", "capsules", "box", "polygon", "position",
                                            "polyline", "file", "contact_height"};

struct Ctx {
  std::string file;
  fs::path dir;
  int length;
  const GoalLimits& lim;
};

int joint_index(const Ctx& c, const YAML::Node& n) {
  std::string s = yaml::string(c.file, n, "joint");
  int j = smpl22::index_of(s);
  if (j < 0) {
    std::vector<std::string> names(smpl22::kNames.begin(), smpl22::kNames.end());
    throw Error(yaml::where(c.file, n, "joint"), "unknown joint '" + s + "' (did you mean '" + yaml::nearest(s, names) + "'?)");
  }
  return j;
}

std::vector<int> joint_list(const Ctx& c, const YAML::Node& g, std::vector<int> dflt) {
  if (g["joint"]) return {joint_index(c, g["joint"])};
  if (!g["joints"]) return dflt;
  YAML::Node n = g["joints"];
  if (n.IsScalar() && n.Scalar() == "all") {
    std::vector<int> all(22);
    std::iota(all.begin(), all.end(), 0);
    return all;
  }
  if (!n.IsSequence()) throw Error(yaml::where(c.file, n, "joints"), "'joints' must be 'all' or a list of joint names");
  std::vector<int> v;
  for (const auto& j : n) v.push_back(joint_index(c, j));
  if (v.empty()) throw Error(yaml::where(c.file, n, "joints"), "'joints' is empty");
  return v;
}

int frame_value(const Ctx& c, const YAML::Node& n, const std::string& key) {
  int f;
  if (n.IsScalar() && (n.Scalar() == "first" || n.Scalar() == "mid" || n.Scalar() == "last")) {
    f = n.Scalar() == "first" ? 0 : n.Scalar() == "mid" ? c.length / 2 : c.length - 1;
  } else {
    f = yaml::integer(c.file, n, key);
    if (f < 0) f += c.length;
  }
  if (f < 0 || f >= c.length)
    throw Error(yaml::where(c.file, n, key), "frame " + n.Scalar() + " is outside the motion's " + std::to_string(c.length) + " frames (0.." +
                                                 std::to_string(c.length - 1) + ")");
  return f;
}

int second_value(const Ctx& c, const YAML::Node& n, const std::string& key) {
  double s = yaml::number(c.file, n, key);
  int f = int(std::lround(s * kMotionFps));
  if (f < 0 || f >= c.length) {
    throw Error(yaml::where(c.file, n, key),
                "time " + n.Scalar() + " s is outside the motion's " + printed(double(c.length - 1) / kMotionFps, "%.2f") + " s");
  }
  return f;
}

std::vector<int> range(const Ctx& c, const YAML::Node& n, const std::string& key, bool seconds) {
  yaml::check_keys(c.file, n, {"from", "to"}, key);
  int a = n["from"] ? (seconds ? second_value(c, n["from"], "from") : frame_value(c, n["from"], "from")) : 0;
  int b = n["to"] ? (seconds ? second_value(c, n["to"], "to") : frame_value(c, n["to"], "to")) : c.length - 1;
  if (b < a) throw Error(yaml::where(c.file, n, key), "'to' comes before 'from'");
  std::vector<int> v;
  for (int f = a; f <= b; ++f) v.push_back(f);
  return v;
}

std::vector<int> frame_list(const Ctx& c, const YAML::Node& g, bool default_all) {
  // Exactly one window key: with two, one would silently win.
  std::vector<std::string> given;
  for (const char* k : {"frame", "time", "frames", "seconds"})
    if (g[k]) given.push_back(k);
  if (given.size() > 1)
    throw Error(yaml::where(c.file, g[given[1]], given[1]), "give one of 'frame', 'time', 'frames' or 'seconds', not both '" + given[0] + "' and '" +
                                                                given[1] + "'");
  std::vector<int> v;
  if (g["frame"]) v = {frame_value(c, g["frame"], "frame")};
  else if (g["time"]) v = {second_value(c, g["time"], "time")};
  else if (g["frames"]) {
    YAML::Node n = g["frames"];
    if (n.IsScalar() && n.Scalar() == "all") v = range(c, YAML::Node(YAML::NodeType::Map), "frames", false);
    else if (n.IsMap()) v = range(c, n, "frames", false);
    else if (n.IsSequence()) {
      if (n.size() > c.lim.max_list) throw Error(yaml::where(c.file, n, "frames"), "frame list longer than the limit");
      for (const auto& f : n) v.push_back(frame_value(c, f, "frames"));
    } else throw Error(yaml::where(c.file, n, "frames"), "'frames' must be 'all', a list, or {from, to}");
  } else if (g["seconds"]) {
    YAML::Node n = g["seconds"];
    if (n.IsMap()) v = range(c, n, "seconds", true);
    else if (n.IsSequence())
      for (const auto& f : n) v.push_back(second_value(c, f, "seconds"));
    else throw Error(yaml::where(c.file, n, "seconds"), "'seconds' must be a list or {from, to}");
  } else if (default_all) {
    for (int f = 0; f < c.length; ++f) v.push_back(f);
  } else {
    throw Error(yaml::where(c.file, g, "frames"), "this goal needs 'frames', 'frame', 'seconds' or 'time'");
  }
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

// [x, y, z] where any entry may be null (unconstrained) -> value and axis flags.
std::array<double, 3> point3(const Ctx& c, const YAML::Node& n, const std::string& key, std::array<bool, 3>* axes, double null_value) {
  if (!n.IsSequence() || (n.size() != 3 && n.size() != 2))
    throw Error(yaml::where(c.file, n, key), "'" + key + "' must be [x, y, z] (y may be null) or [x, z]");
  std::array<double, 3> p{0, 0, 0};
  std::array<bool, 3> ax{true, true, true};
  if (n.size() == 2) {
    p[0] = yaml::number(c.file, n[0], key), p[2] = yaml::number(c.file, n[1], key), p[1] = null_value, ax[1] = false;
  } else {
    for (int i = 0; i < 3; ++i) {
      if (n[i].IsNull() || (n[i].IsScalar() && n[i].Scalar() == "~")) p[size_t(i)] = null_value, ax[size_t(i)] = false;
      else p[size_t(i)] = yaml::number(c.file, n[i], key);
    }
  }
  if (axes) *axes = ax;
  return p;
}

std::vector<std::array<double, 3>> read_points_file(const Ctx& c, const YAML::Node& n, std::array<bool, 3>& axes) {
  fs::path p = yaml::string(c.file, n, "file");
  if (p.is_relative()) p = c.dir / p;
  if (!fs::exists(p)) throw Error(yaml::where(c.file, n, "file"), "trajectory file not found: " + p.string());
  std::vector<std::array<double, 3>> pts;
  int cols = 0;
  if (p.extension() == ".npy") {
    NpyArray a = read_npy(p);
    if (a.shape.size() != 2 || (a.shape[1] != 2 && a.shape[1] != 3))
      throw Error({p.string()}, "trajectory .npy must have shape [N, 2] (x, z) or [N, 3] (x, y, z)");
    cols = int(a.shape[1]);
    for (int64_t i = 0; i < a.shape[0]; ++i)
      pts.push_back(cols == 3 ? std::array<double, 3>{a.data[size_t(i * 3)], a.data[size_t(i * 3 + 1)], a.data[size_t(i * 3 + 2)]}
                              : std::array<double, 3>{a.data[size_t(i * 2)], 0.0, a.data[size_t(i * 2 + 1)]});
  } else {
    std::istringstream in(read_text_file(p));
    std::string line;
    int ln = 0;
    while (std::getline(in, line)) {
      ++ln;
      if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
      std::vector<double> v;
      std::stringstream ls(line);
      std::string cell;
      while (std::getline(ls, cell, ',')) {
        char* end = nullptr;
        double d = std::strtod(cell.c_str(), &end);
        if (end == cell.c_str() || !std::isfinite(d)) {
          if (ln == 1 && v.empty()) break;  // header row
          throw Error({p.string(), ln}, "number expected in CSV, found '" + cell + "'");
        }
        v.push_back(d);
      }
      if (v.empty()) continue;
      if (v.size() != 2 && v.size() != 3) throw Error({p.string(), ln}, "CSV rows need 2 (x,z) or 3 (x,y,z) numbers, found " + std::to_string(v.size()));
      if (cols && int(v.size()) != cols) throw Error({p.string(), ln}, "CSV rows must all have the same number of columns");
      cols = int(v.size());
      pts.push_back(cols == 3 ? std::array<double, 3>{v[0], v[1], v[2]} : std::array<double, 3>{v[0], 0.0, v[1]});
      if (pts.size() > c.lim.max_list) throw Error({p.string(), ln}, "more trajectory points than the limit");
    }
  }
  if (pts.size() < 2) throw Error({p.string()}, "a trajectory needs at least 2 points");
  axes = {true, cols == 3, true};
  return pts;
}

// Targets at each frame: the polyline walked at constant speed over the frame range.
std::vector<std::array<double, 3>> resample(const std::vector<std::array<double, 3>>& pts, size_t n) {
  std::vector<double> cum{0};
  for (size_t i = 1; i < pts.size(); ++i)
    cum.push_back(cum.back() + std::hypot(pts[i][0] - pts[i - 1][0], pts[i][1] - pts[i - 1][1], pts[i][2] - pts[i - 1][2]));
  std::vector<std::array<double, 3>> out;
  for (size_t k = 0; k < n; ++k) {
    double s = n > 1 ? cum.back() * double(k) / double(n - 1) : 0;
    size_t i = size_t(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin());
    i = std::clamp<size_t>(i, 1, pts.size() - 1);
    double seg = cum[i] - cum[i - 1], t = seg > 0 ? (s - cum[i - 1]) / seg : 0;
    out.push_back({pts[i - 1][0] + t * (pts[i][0] - pts[i - 1][0]), pts[i - 1][1] + t * (pts[i][1] - pts[i - 1][1]),
                   pts[i - 1][2] + t * (pts[i][2] - pts[i - 1][2])});
  }
  return out;
}

// Speeds and accelerations are violations per second: weighed per frame by default (1 m/s of
// skating weighs like 5 cm of a goal in metres), so the body does not drown the goals.
constexpr double kPerSecondWeight = 1.0 / kMotionFps;

double positive(const Ctx& c, const YAML::Node& n, const char* key) {
  double v = yaml::number(c.file, n, key);
  if (!(v > 0)) throw Error(yaml::where(c.file, n, key), std::string(key) + " must be > 0");
  return v;
}

Goal parse_goal(const Ctx& c, const YAML::Node& g, int index) {
  yaml::check_keys(c.file, g, kGoalKeys, "goal");
  std::string t = yaml::string(c.file, yaml::require(c.file, g, "type"), "type");
  if (std::find(kTypes.begin(), kTypes.end(), t) == kTypes.end())
    throw Error(yaml::where(c.file, g["type"], "type"), "unknown goal type '" + t + "' (did you mean '" + yaml::nearest(t, kTypes) + "'?)");
  Goal o;
  o.name = g["name"] ? yaml::string(c.file, g["name"], "name") : t + "#" + std::to_string(index);
  if (g["weight"]) {
    o.weight = yaml::number(c.file, g["weight"], "weight");
    if (o.weight < 0) throw Error(yaml::where(c.file, g["weight"], "weight"), "weight must be >= 0");
  }
  if (g["tolerance"]) {
    o.tolerance = yaml::number(c.file, g["tolerance"], "tolerance");
    if (o.tolerance < 0) throw Error(yaml::where(c.file, g["tolerance"], "tolerance"), "tolerance must be >= 0");
  }
  if (g["margin"]) o.margin = yaml::number(c.file, g["margin"], "margin");
  if (g["capsules"]) o.capsules = yaml::boolean(c.file, g["capsules"], "capsules");
  std::vector<int> all(22);
  std::iota(all.begin(), all.end(), 0);
  if (t == "joint_height" || t == "head_height") {
    o.type = GoalType::kJointHeight;
    o.joints = joint_list(c, g, {smpl22::kHead});
    std::string op = yaml::string(c.file, yaml::require(c.file, g, "op"), "op");
    if (op == "<=") o.op = Compare::kLessEqual;
    else if (op == ">=") o.op = Compare::kGreaterEqual;
    else if (op == "=" || op == "==") o.op = Compare::kEqual;
    else throw Error(yaml::where(c.file, g["op"], "op"), "op must be '<=', '>=' or '=', found '" + op + "'");
    o.value = yaml::number(c.file, yaml::require(c.file, g, "value"), "value");
    o.frames = frame_list(c, g, false);
  } else if (t == "obstacle") {
    o.type = GoalType::kObstacle;
    o.joints = joint_list(c, g, all);
    o.frames = frame_list(c, g, true);
    if (!g["tolerance"]) o.tolerance = 0.0;
  } else if (t == "region") {
    o.joints = joint_list(c, g, all);
    o.frames = frame_list(c, g, true);
    if (!g["tolerance"]) o.tolerance = 0.0;
    if (g["box"] && g["polygon"]) throw Error(yaml::where(c.file, g, "region"), "a region is a box or a polygon, not both");
    if (g["box"]) {
      o.type = GoalType::kRegionBox;
      YAML::Node b = g["box"];
      yaml::check_keys(c.file, b, {"min", "max"}, "box");
      double inf = std::numeric_limits<double>::infinity();
      if (b["min"]) o.box_min = point3(c, b["min"], "min", nullptr, -inf);
      if (b["max"]) o.box_max = point3(c, b["max"], "max", nullptr, inf);
      for (int i = 0; i < 3; ++i)
        if (o.box_max[size_t(i)] < o.box_min[size_t(i)]) throw Error(yaml::where(c.file, b, "box"), "box max is below min");
    } else if (g["polygon"]) {
      o.type = GoalType::kRegionPolygon;
      YAML::Node p = g["polygon"];
      if (!p.IsSequence() || p.size() < 3) throw Error(yaml::where(c.file, p, "polygon"), "a polygon needs at least 3 [x, z] vertices");
      if (p.size() > c.lim.max_list) throw Error(yaml::where(c.file, p, "polygon"), "polygon longer than the limit");
      for (const auto& v : p) {
        auto xy = yaml::numbers(c.file, v, "polygon", 2);
        // A corner given twice in a row, or the first repeated at the end to close the ring (as
        // GIS tools write it), is one corner.
        if (o.polygon.empty() || o.polygon.back() != std::array<double, 2>{xy[0], xy[1]}) o.polygon.push_back({xy[0], xy[1]});
      }
      if (o.polygon.size() > 1 && o.polygon.front() == o.polygon.back()) o.polygon.pop_back();
      if (o.polygon.size() < 3) throw Error(yaml::where(c.file, p, "polygon"), "a polygon needs at least 3 distinct [x, z] vertices");
      if (!is_simple_polygon(o.polygon))
        throw Error(yaml::where(c.file, p, "polygon"),
                    "the polygon's edges cross or touch (a bow tie, or a corner visited twice): one ring that bounds one region expected");
    } else {
      throw Error(yaml::where(c.file, g, "region"), "a region needs 'box' or 'polygon'");
    }
  } else if (t == "under_ceiling") {
    o.type = GoalType::kUnderCeiling;
    o.joints = joint_list(c, g, {smpl22::kHead});
    o.frames = frame_list(c, g, true);
    if (!g["tolerance"]) o.tolerance = 0.0;
  } else if (t == "ground_contact") {
    o.type = GoalType::kGroundContact;
    o.joints = joint_list(c, g, {smpl22::kLeftAnkle, smpl22::kRightAnkle, smpl22::kLeftFoot, smpl22::kRightFoot});
    o.frames = frame_list(c, g, true);
    if (!g["tolerance"]) o.tolerance = 0.01;
  } else if (t == "foot_skating") {
    o.type = GoalType::kFootSkating;
    if (!g["weight"]) o.weight = kPerSecondWeight;
    o.joints = joint_list(c, g, {smpl22::kLeftFoot, smpl22::kRightFoot});
    o.frames = frame_list(c, g, true);
    o.value = g["value"] ? positive(c, g["value"], "value") : physical::kSkateSpeed;
    o.contact_height = g["contact_height"] ? positive(c, g["contact_height"], "contact_height") : physical::kContactHeight;
    if (!g["tolerance"]) o.tolerance = 0.0;
  } else if (t == "self_collision") {
    o.type = GoalType::kSelfCollision;
    if (g["joint"] || g["joints"]) throw Error(yaml::where(c.file, g, "self_collision"), "self_collision checks every pair of non-adjacent bones: no 'joints'");
    o.joints = all;
    o.frames = frame_list(c, g, true);
    if (!g["tolerance"]) o.tolerance = 0.01;
  } else if (t == "speed_limit" || t == "acceleration_limit") {
    const bool speed = t == "speed_limit";
    o.type = speed ? GoalType::kSpeedLimit : GoalType::kAccelerationLimit;
    if (!g["weight"]) o.weight = speed ? kPerSecondWeight : kPerSecondWeight * kPerSecondWeight;
    o.joints = joint_list(c, g, all);
    o.frames = frame_list(c, g, true);
    if (o.frames.size() < (speed ? 2u : 3u))
      throw Error(yaml::where(c.file, g, t), t + " needs a window of at least " + (speed ? "2" : "3") + " frames");
    o.value = g["value"] ? positive(c, g["value"], "value") : speed ? physical::kDataSpeed999 : physical::kDataAcceleration999;
    if (!g["tolerance"]) o.tolerance = 0.0;
  } else if (t == "waypoint") {
    o.type = GoalType::kWaypoint;
    o.joints = {g["joint"] ? joint_index(c, g["joint"]) : int(smpl22::kPelvis)};
    o.frames = frame_list(c, g, false);
    auto p = point3(c, yaml::require(c.file, g, "position"), "position", &o.axes, 0.0);
    if (!o.axes[0] && !o.axes[1] && !o.axes[2])
      throw Error(yaml::where(c.file, g["position"], "position"), "every axis of 'position' is null: a waypoint needs at least one coordinate");
    o.targets.assign(o.frames.size(), p);
    if (!g["tolerance"]) o.tolerance = 0.05;
  } else {  // trajectory
    o.type = GoalType::kTrajectory;
    o.joints = {g["joint"] ? joint_index(c, g["joint"]) : int(smpl22::kPelvis)};
    o.frames = frame_list(c, g, true);
    std::vector<std::array<double, 3>> pts;
    if (g["polyline"] && g["file"]) throw Error(yaml::where(c.file, g, "trajectory"), "give 'polyline' or 'file', not both");
    if (g["polyline"]) {
      YAML::Node pl = g["polyline"];
      if (!pl.IsSequence() || pl.size() < 2) throw Error(yaml::where(c.file, pl, "polyline"), "a polyline needs at least 2 points");
      for (const auto& v : pl) pts.push_back(point3(c, v, "polyline", &o.axes, 0.0));
    } else if (g["file"]) {
      pts = read_points_file(c, g["file"], o.axes);
    } else {
      throw Error(yaml::where(c.file, g, "trajectory"), "a trajectory needs 'polyline' or 'file'");
    }
    o.targets = resample(pts, o.frames.size());
    if (!g["tolerance"]) o.tolerance = 0.1;
  }
  return o;
}
}  // namespace

static GoalSpec parse_goal_spec_impl(const std::string& text, const fs::path& path, int length_override, const GoalLimits& lim) {
  const std::string file = path.string();
  YAML::Node root = yaml::load(text, file);
  yaml::check_keys(file, root, kTop, "goal spec");
  GoalSpec s;
  s.file = path;
  if (root["prompt"]) s.prompt = yaml::string(file, root["prompt"], "prompt");
  if (root["length"] && root["seconds"])
    throw Error(yaml::where(file, root["seconds"], "seconds"), "give 'length' (frames) or 'seconds', not both");
  if (root["length"]) s.length = yaml::integer(file, root["length"], "length");
  else if (root["seconds"]) s.length = int(std::lround(yaml::number(file, root["seconds"], "seconds") * kMotionFps));
  if (length_override > 0) s.length = length_override;
  if (s.length < 2 || s.length > 100000)
    throw Error(yaml::where(file, root["length"] ? root["length"] : root, "length"), "length must be 2..100000 frames (20 fps), found " + std::to_string(s.length));
  if (root["scene"]) {
    s.scene = yaml::string(file, root["scene"], "scene");
    if (s.scene.is_relative()) s.scene = path.parent_path() / s.scene;
    if (!fs::exists(s.scene)) throw Error(yaml::where(file, root["scene"], "scene"), "scene file not found: " + s.scene.string());
  }
  YAML::Node gs = yaml::require(file, root, "goals");
  if (!gs.IsSequence()) throw Error(yaml::where(file, gs, "goals"), "'goals' must be a list");
  if (gs.size() > lim.max_goals) throw Error(yaml::where(file, gs, "goals"), std::to_string(gs.size()) + " goals exceed the limit " + std::to_string(lim.max_goals));
  Ctx c{file, path.parent_path(), s.length, lim};
  int i = 0;
  for (const auto& g : gs) s.goals.push_back(parse_goal(c, g, i++));
  if (s.needs_scene() && s.scene.empty())
    throw Error(yaml::where(file, root, "scene"), "obstacle and under_ceiling goals need a 'scene'");
  return s;
}

GoalSpec read_goal_spec(const fs::path& path, int length_override, const GoalLimits& lim) {
  return parse_goal_spec(read_text_file(path), path, length_override, lim);
}

// yaml-cpp conversions deep inside a spec throw YAML::Exception: report them with the mark.
GoalSpec parse_goal_spec(const std::string& text, const fs::path& path, int length_override, const GoalLimits& lim) {
  try {
    return parse_goal_spec_impl(text, path, length_override, lim);
  } catch (const YAML::Exception& e) {
    throw Error({path.string(), e.mark.line + 1, e.mark.column + 1}, "YAML: " + e.msg);
  }
}

void add_quick_goals(GoalSpec& spec, const QuickGoals& q) {
  if (spec.length < 2) throw Error("goals: a length is needed before --avoid or --arrive (--length, --seconds or the spec's)");
  if (q.avoid) {
    Goal g;
    g.type = GoalType::kObstacle;
    g.name = "avoid_scene";
    g.joints.resize(22);
    std::iota(g.joints.begin(), g.joints.end(), 0);
    g.frames.resize(size_t(spec.length));
    std::iota(g.frames.begin(), g.frames.end(), 0);
    g.tolerance = 0.0;
    g.margin = q.avoid_margin;
    g.capsules = true;
    spec.goals.push_back(g);
  }
  if (q.physical) {
    std::vector<int> all(static_cast<size_t>(spec.length));
    std::iota(all.begin(), all.end(), 0);
    Goal feet;
    feet.type = GoalType::kFootSkating;
    feet.name = "planted_feet";
    feet.joints = {smpl22::kLeftFoot, smpl22::kRightFoot};
    feet.frames = all;
    feet.value = physical::kSkateSpeed;
    feet.contact_height = physical::kContactHeight;
    feet.tolerance = 0.0;
    feet.weight = kPerSecondWeight;
    spec.goals.push_back(feet);
    Goal self;
    self.type = GoalType::kSelfCollision;
    self.name = "no_self_collision";
    self.joints.resize(22);
    std::iota(self.joints.begin(), self.joints.end(), 0);
    self.frames = all;
    self.tolerance = 0.01;
    spec.goals.push_back(self);
  }
  if (q.arrive) {
    // Every motion starts at the origin. An arrival farther than a sprinter covers in the motion's
    // time is a typo (centimetres for metres) or a wrong sign, not a goal: say so before seconds of
    // optimisation end in a FAIL.
    constexpr double kSprinterSpeed = 12.0;  // m/s, faster than any human top speed
    const double seconds = double(spec.length - 1) / kMotionFps, d = std::hypot(q.arrive_xz[0], q.arrive_xz[1]);
    if (!std::isfinite(d) || d > kSprinterSpeed * seconds) {
      std::ostringstream m;
      m << "--arrive " << q.arrive_xz[0] << "," << q.arrive_xz[1] << " is " << d << " m from the start, farther than a body covers in "
        << seconds << " s (" << kSprinterSpeed << " m/s, a sprinter's top speed); give metres, a nearer arrival or a longer --seconds";
      throw Error(m.str());
    }
    Goal g;
    g.type = GoalType::kWaypoint;
    g.name = "arrive";
    g.joints = {int(smpl22::kPelvis)};
    g.frames = {spec.length - 1};
    g.targets = {{q.arrive_xz[0], 0.0, q.arrive_xz[1]}};
    g.axes = {true, false, true};
    g.tolerance = q.arrive_tolerance;
    spec.goals.push_back(g);
  }
}

}  // namespace maskctl::goals
