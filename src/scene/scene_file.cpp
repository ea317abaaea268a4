#include "maskctl/scene/scene_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>

#include <cmath>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/file_extension.hpp"
#include "maskctl/core/yaml_util.hpp"
#include "maskctl/scene/mesh_io.hpp"
#include "maskctl/scene/primitives.hpp"

namespace maskctl::scene {
namespace fs = std::filesystem;

TriangleMesh Scene::combined() const {
  TriangleMesh m;
  for (const auto& o : objects) append(m, o.mesh);
  return m;
}

std::vector<SdfObject> Scene::sdf_objects() const {
  std::vector<SdfObject> v;
  for (const auto& o : objects) v.push_back({&o.mesh, o.report.closed});
  return v;
}

std::vector<SdfObject> Scene::obstacle_objects() const {
  std::vector<SdfObject> v;
  for (const auto& o : objects)
    if (!o.walkable) v.push_back({&o.mesh, o.report.closed});
  return v;
}

bool Scene::has_walkable() const {
  return std::any_of(objects.begin(), objects.end(), [](const SceneObject& o) { return o.walkable; });
}

namespace {
const std::vector<std::string> kTop = {"name", "units", "up_axis", "voxel", "padding", "sign", "bounds", "floor",
                                       "floor_probe", "ceiling_probe", "height_cell", "objects"};
const std::vector<std::string> kObj = {"name", "mesh", "box", "sphere", "cylinder", "plane", "translate", "rotate_y",
                                       "rotate", "scale", "units", "walkable"};

float unit_scale(const std::string& file, const YAML::Node& n) {
  std::string u = yaml::string(file, n, "units");
  if (u == "m") return 1.f;
  if (u == "cm") return 0.01f;
  if (u == "mm") return 0.001f;
  if (u == "in") return 0.0254f;
  throw Error(yaml::where(file, n, "units"), "units must be m, cm, mm or in, found '" + u + "'");
}

std::array<float, 3> vec3(const std::string& file, const YAML::Node& n, const std::string& key) {
  auto v = yaml::numbers(file, n, key, 3);
  return {float(v[0]), float(v[1]), float(v[2])};
}

float positive(const std::string& file, const YAML::Node& n, const std::string& key) {
  double v = yaml::number(file, n, key);
  if (!(v > 0)) throw Error(yaml::where(file, n, key), "'" + key + "' must be > 0, found " + n.Scalar());
  return float(v);
}

// A primitive's resolution: bounded, since a billion segments is a 12 GB mesh before any check.
int resolution(const std::string& file, const YAML::Node& n, const std::string& key, int lo, int hi) {
  const int v = yaml::integer(file, n, key);
  if (v < lo || v > hi)
    throw Error(yaml::where(file, n, key), "'" + key + "' must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", found " + n.Scalar());
  return v;
}
constexpr int kMaxSegments = 1024, kMaxSubdivisions = 256;

// Rotation from Euler angles in degrees, applied x, then y, then z (R = Rz Ry Rx).
std::array<float, 9> rotation(float ax, float ay, float az) {
  float a = ax * float(M_PI) / 180, b = ay * float(M_PI) / 180, c = az * float(M_PI) / 180;
  float ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b), cc = std::cos(c), sc = std::sin(c);
  // Rz * Ry * Rx
  return {cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa,
          sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa,
          -sb, cb * sa, cb * ca};
}
}  // namespace

static Scene parse_scene_impl(const std::string& text, const fs::path& path, bool self_intersections) {
  const std::string file = path.string();
  YAML::Node root = yaml::load(text, file);
  yaml::check_keys(file, root, kTop, "scene");
  Scene s;
  s.file = path;
  float scene_units = root["units"] ? unit_scale(file, root["units"]) : 1.f;
  bool z_up = false;
  if (root["up_axis"]) {
    std::string up = yaml::string(file, root["up_axis"], "up_axis");
    if (up != "y" && up != "z") throw Error(yaml::where(file, root["up_axis"], "up_axis"), "up_axis must be 'y' or 'z', found '" + up + "'");
    z_up = up == "z";
  }
  if (root["voxel"]) s.bake.voxel = positive(file, root["voxel"], "voxel");
  // Coarser than this, the grid cannot tell a limb from the wall it touches.
  if (s.bake.voxel > 0.5f) throw Error(yaml::where(file, root["voxel"], "voxel"), "'voxel' must be at most 0.5 m, found " + root["voxel"].Scalar());
  if (root["padding"]) s.bake.padding = float(yaml::number(file, root["padding"], "padding"));
  if (s.bake.padding < 0) throw Error(yaml::where(file, root["padding"], "padding"), "'padding' must be >= 0, found " + root["padding"].Scalar());
  if (root["sign"]) {
    std::string m = yaml::string(file, root["sign"], "sign");
    if (m == "ray_parity") s.bake.sign = SignMethod::kRayParity;
    else if (m == "cgal") s.bake.sign = SignMethod::kCgalSide;
    else if (m == "winding_number") s.bake.sign = SignMethod::kWindingNumber;
    else if (m == "none") s.bake.sign = SignMethod::kNone;
    else throw Error(yaml::where(file, root["sign"], "sign"), "sign must be ray_parity, cgal, winding_number or none, found '" + m + "'");
  }
  if (root["bounds"]) {
    YAML::Node b = root["bounds"];
    yaml::check_keys(file, b, {"min", "max"}, "bounds");
    s.bake.box.min = vec3(file, yaml::require(file, b, "min"), "min");
    s.bake.box.max = vec3(file, yaml::require(file, b, "max"), "max");
    for (int c = 0; c < 3; ++c)
      if (!(s.bake.box.max[c] > s.bake.box.min[c])) throw Error(yaml::where(file, b, "bounds"), "bounds: max must exceed min on every axis");
  }
  if (root["floor"]) s.floor_height = float(yaml::number(file, root["floor"], "floor"));
  if (root["floor_probe"]) s.floor_probe = float(yaml::number(file, root["floor_probe"], "floor_probe"));
  if (root["ceiling_probe"]) s.ceiling_probe = float(yaml::number(file, root["ceiling_probe"], "ceiling_probe"));
  if (root["height_cell"]) s.height_cell = positive(file, root["height_cell"], "height_cell");
  YAML::Node objs = yaml::require(file, root, "objects");
  if (!objs.IsSequence()) throw Error(yaml::where(file, objs, "objects"), "'objects' must be a list");
  if (objs.size() > 100000) throw Error(yaml::where(file, objs, "objects"), "more than 100000 objects");
  int idx = 0;
  for (const auto& o : objs) {
    yaml::check_keys(file, o, kObj, "object");
    SceneObject so;
    so.name = o["name"] ? yaml::string(file, o["name"], "name") : "object" + std::to_string(idx);
    {
      std::string lower = so.name;
      for (auto& ch : lower) ch = char(std::tolower(static_cast<unsigned char>(ch)));
      so.walkable = lower == "floor" || lower == "ground";
    }
    if (o["walkable"]) so.walkable = yaml::boolean(file, o["walkable"], "walkable");
    ++idx;
    int kinds = 0;
    TriangleMesh m;
    float units = o["units"] ? unit_scale(file, o["units"]) : scene_units;
    if (o["mesh"]) {
      ++kinds;
      fs::path mp = yaml::string(file, o["mesh"], "mesh");
      if (mp.is_relative()) mp = path.parent_path() / mp;
      if (!fs::exists(mp)) throw Error(yaml::where(file, o["mesh"], "mesh"), "mesh file not found: " + mp.string());
      m = read_mesh(mp);
      so.source = mp.string();
    }
    if (o["box"]) {
      ++kinds;
      YAML::Node b = o["box"];
      yaml::check_keys(file, b, {"size", "subdivisions"}, "box");
      auto sz = vec3(file, yaml::require(file, b, "size"), "size");
      for (float v : sz)
        if (!(v > 0)) throw Error(yaml::where(file, b["size"], "size"), "box sizes must be > 0");
      m = make_box(sz[0], sz[1], sz[2], b["subdivisions"] ? resolution(file, b["subdivisions"], "subdivisions", 1, kMaxSubdivisions) : 1);
      so.source = "box";
    }
    if (o["sphere"]) {
      ++kinds;
      YAML::Node b = o["sphere"];
      yaml::check_keys(file, b, {"radius", "segments"}, "sphere");
      m = make_sphere(positive(file, yaml::require(file, b, "radius"), "radius"),
                      b["segments"] ? resolution(file, b["segments"], "segments", 3, kMaxSegments) : 24);
      so.source = "sphere";
    }
    if (o["cylinder"]) {
      ++kinds;
      YAML::Node b = o["cylinder"];
      yaml::check_keys(file, b, {"radius", "height", "segments"}, "cylinder");
      m = make_cylinder(positive(file, yaml::require(file, b, "radius"), "radius"), positive(file, yaml::require(file, b, "height"), "height"),
                        b["segments"] ? resolution(file, b["segments"], "segments", 3, kMaxSegments) : 24);
      so.source = "cylinder";
    }
    if (o["plane"]) {
      ++kinds;
      YAML::Node b = o["plane"];
      yaml::check_keys(file, b, {"size", "subdivisions"}, "plane");
      auto sz = yaml::numbers(file, yaml::require(file, b, "size"), "size", 2);
      if (!(sz[0] > 0 && sz[1] > 0)) throw Error(yaml::where(file, b["size"], "size"), "plane sizes must be > 0");
      m = make_plane(float(sz[0]), float(sz[1]), b["subdivisions"] ? resolution(file, b["subdivisions"], "subdivisions", 1, kMaxSubdivisions) : 1);
      so.source = "plane";
    }
    if (kinds != 1)
      throw Error(yaml::where(file, o, so.name), "object '" + so.name + "' needs exactly one of mesh, box, sphere, cylinder, plane");
    // Transform: units and up axis first (mesh files), then scale, rotate, translate.
    std::array<float, 3> sc{1, 1, 1};
    if (o["scale"]) {
      if (o["scale"].IsSequence()) {
        sc = vec3(file, o["scale"], "scale");
        // A negative component mirrors (the winding is turned back in transformed()); a zero one
        // flattens the object into a sheet that is no obstacle.
        for (float v : sc)
          if (v == 0) throw Error(yaml::where(file, o["scale"], "scale"), "scale components must not be 0 (negative mirrors)");
      } else {
        sc[0] = sc[1] = sc[2] = positive(file, o["scale"], "scale");
      }
    }
    std::array<float, 3> rot{0, 0, 0};
    if (o["rotate_y"] && o["rotate"])
      throw Error(yaml::where(file, o["rotate"], "rotate"), "give 'rotate_y' or 'rotate', not both");
    if (o["rotate_y"]) rot[1] = float(yaml::number(file, o["rotate_y"], "rotate_y"));
    if (o["rotate"]) rot = vec3(file, o["rotate"], "rotate");
    std::array<float, 3> tr{0, 0, 0};
    if (o["translate"]) tr = vec3(file, o["translate"], "translate");
    float u = so.source == "box" || so.source == "sphere" || so.source == "cylinder" || so.source == "plane" ? scene_units : units;
    if (z_up && o["mesh"]) {
      for (auto& v : m.vertices) v = {v[0], v[2], -v[1]};
    }
    auto R = rotation(rot[0], rot[1], rot[2]);
    Affine a{};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) a[size_t(4 * i + j)] = R[size_t(3 * i + j)] * sc[size_t(j)] * u;
      a[size_t(4 * i + 3)] = tr[size_t(i)] * scene_units;
    }
    m = transformed(m, a);
    so.report = check_and_repair(m, so.mesh, self_intersections);
    if (!so.report.usable)
      throw Error(yaml::where(file, o, so.name), "object '" + so.name + "' (" + so.source + ") cannot be used: " + so.report.reason);
    s.objects.push_back(std::move(so));
  }
  if (s.objects.empty()) throw Error(yaml::where(file, objs, "objects"), "scene has no objects");
  return s;
}

Scene read_scene(const fs::path& path, bool self_intersections) { return parse_scene(read_text_file(path), path, self_intersections); }

Scene parse_scene(const std::string& text, const fs::path& path, bool self_intersections) {
  try {
    return parse_scene_impl(text, path, self_intersections);
  } catch (const YAML::Exception& e) {
    throw Error({path.string(), e.mark.line + 1, e.mark.column + 1}, "YAML: " + e.msg);
  }
}

Scene scene_from_mesh(const fs::path& mesh, const std::string& units, const std::string& up_axis,
                      const std::vector<std::array<double, 2>>& also_cover, bool self_intersections) {
  // Through the YAML reader, so units, axes, validation and repair are exactly a scene file's.
  // Double-quoted YAML scalars: a path or name with quotes or backslashes stays one string.
  auto quoted = [](const std::string& v) {
    std::string q = "\"";
    for (char c : v) q += c == '"' || c == '\\' ? std::string("\\") + c : std::string(1, c);
    return q + "\"";
  };
  const std::string name = quoted(mesh.stem().string());
  std::string yaml = "name: " + name + "\nunits: " + quoted(units) + "\nup_axis: " + quoted(up_axis) + "\nobjects:\n  - name: " + name +
                     "\n    mesh: " + quoted(fs::absolute(mesh).string()) + "\n";
  Scene s = parse_scene(yaml, mesh.string() + " (as a scene)", self_intersections);
  if (s.has_walkable()) return s;
  Box3 b = bounds(s.objects[0].mesh);
  double lo[2] = {std::min(0.0, double(b.min[0])), std::min(0.0, double(b.min[2]))};
  double hi[2] = {std::max(0.0, double(b.max[0])), std::max(0.0, double(b.max[2]))};
  for (const auto& p : also_cover)
    for (int c = 0; c < 2; ++c) lo[c] = std::min(lo[c], p[size_t(c)]), hi[c] = std::max(hi[c], p[size_t(c)]);
  SceneObject floor;
  floor.name = "floor";
  floor.source = "plane";
  floor.walkable = true;
  TriangleMesh plane = make_plane(float(hi[0] - lo[0] + 3.0), float(hi[1] - lo[1] + 3.0), 4);
  for (auto& v : plane.vertices) v[0] += float(0.5 * (lo[0] + hi[0])), v[2] += float(0.5 * (lo[1] + hi[1]));
  floor.report = check_and_repair(plane, floor.mesh);
  s.objects.insert(s.objects.begin(), std::move(floor));
  return s;
}

Scene read_scene_or_mesh(const fs::path& path, const std::string& units, const std::string& up_axis,
                         const std::vector<std::array<double, 2>>& also_cover, bool self_intersections) {
  const std::string ext = lower_extension(path);
  if (ext == ".yaml" || ext == ".yml") return read_scene(path, self_intersections);
  if (ext == ".obj" || ext == ".ply" || ext == ".off" || ext == ".stl") return scene_from_mesh(path, units, up_axis, also_cover, self_intersections);
  throw Error({path.string()}, "a scene is a .yaml file or a mesh (.obj, .ply, .off, .stl), found '" + ext + "'");
}

}  // namespace maskctl::scene
