#pragma once
// Mesh files through OpenMesh's readers: OBJ, PLY, STL (ASCII and binary), and OFF through our own
// (src/scene/off_reader.hpp says why), read as a polygon
// soup (no connectivity, so no face is dropped for clashing with another). Polygons are triangulated
// (polygon_triangulation.hpp); counts are checked against documented limits before use.
#include <filesystem>

#include "maskctl/scene/mesh.hpp"

namespace maskctl::scene {

struct MeshLimits {
  size_t max_vertices = 20'000'000;
  size_t max_faces = 20'000'000;
  size_t max_face_vertices = 1024;  // corners of one polygon (OFF and OBJ faces are polygons)
};

TriangleMesh read_mesh(const std::filesystem::path& path, const MeshLimits& limits = {});
void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh);  // by extension

}  // namespace maskctl::scene
