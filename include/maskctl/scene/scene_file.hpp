#pragma once
// Scene description (YAML): meshes and primitives with transforms, units and up axis, bake
// settings. Meshes are validated on load (mesh_check.hpp); what cannot be used is refused
// with the file and the reason. docs/goals.md documents the schema.
#include <filesystem>
#include <string>
#include <vector>

#include "maskctl/scene/bake.hpp"
#include "maskctl/scene/mesh.hpp"
#include "maskctl/scene/mesh_check.hpp"

namespace maskctl::scene {

struct SceneObject {
  std::string name;
  std::string source;  // mesh path or primitive kind
  TriangleMesh mesh;   // world space, metres, Y up, validated and repaired
  MeshReport report;
  // A surface the body stands on (floor, ground, stairs): part of the floor height map, not an
  // obstacle. Default: true for objects named floor or ground (any case), else false.
  bool walkable = false;
};

struct Scene {
  std::filesystem::path file;
  std::vector<SceneObject> objects;
  BakeOptions bake;
  float floor_height = 0.f;  // where no surface lies below
  float floor_probe = 0.5f;  // floor = first surface below this height
  float ceiling_probe = 1.0f;  // ceiling = first surface above this height
  float height_cell = 0.05f;
  TriangleMesh combined() const;
  std::vector<SdfObject> sdf_objects() const;
  std::vector<SdfObject> obstacle_objects() const;  // the non-walkable ones
  bool has_walkable() const;
};

// `self_intersections` false skips CGAL's self-intersection test (only reported, never repaired;
// on a 1 M-triangle mesh it is 4.8 of 8 s of the check): what goal compilation reads with.
Scene read_scene(const std::filesystem::path& path, bool self_intersections = true);
Scene parse_scene(const std::string& yaml_text, const std::filesystem::path& path, bool self_intersections = true);

// A scene from one bare mesh file (OBJ, PLY, OFF, STL), no YAML needed: the mesh in `units`
// (m, cm, mm, in) with `up_axis` y or z, and, unless its name says it is walkable, a floor plane
// at y = 0 under it that also covers every point of `also_cover` (xz: where the motion starts
// and goes) by 1.5 m. The mesh is an obstacle.
Scene scene_from_mesh(const std::filesystem::path& mesh, const std::string& units = "m", const std::string& up_axis = "y",
                      const std::vector<std::array<double, 2>>& also_cover = {}, bool self_intersections = true);
// A scene YAML or a bare mesh, by extension (.yaml / .yml or a mesh format).
Scene read_scene_or_mesh(const std::filesystem::path& path, const std::string& units = "m", const std::string& up_axis = "y",
                         const std::vector<std::array<double, 2>>& also_cover = {}, bool self_intersections = true);

}  // namespace maskctl::scene
