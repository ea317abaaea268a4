#pragma once
// Mesh validation (CGAL Polygon Mesh Processing, behind this plain interface): closed or open,
// consistently oriented, degenerate and duplicate faces, self-intersections. Repairs what can
// be repaired (duplicates, degenerate faces, orientation) and says what it did.
#include <string>
#include <vector>

#include "maskctl/scene/mesh.hpp"

namespace maskctl::scene {

struct MeshReport {
  size_t vertices = 0, faces = 0;
  bool closed = false;
  bool oriented = true;           // consistently oriented (after repair)
  bool outward = true;            // closed and bounding a volume with outward normals
  size_t degenerate_faces = 0;    // removed
  size_t duplicate_faces = 0;     // removed
  bool self_intersects = false;
  bool usable = true;             // false: refuse (reason says why)
  std::vector<std::string> repairs;
  std::string reason;
};

// Checks `mesh` and returns the repaired mesh in `repaired` (may alias a copy of the input).
MeshReport check_and_repair(const TriangleMesh& mesh, TriangleMesh& repaired, bool check_self_intersections = true);

// Reference queries with CGAL (tests, --exact, benchmarks): AABB-tree squared distance and
// Side_of_triangle_mesh for closed meshes.
class CgalReference {
 public:
  explicit CgalReference(const TriangleMesh& mesh);
  ~CgalReference();
  CgalReference(const CgalReference&) = delete;
  CgalReference& operator=(const CgalReference&) = delete;
  double squared_distance(const std::array<double, 3>& p) const;
  bool inside(const std::array<double, 3>& p) const;  // closed meshes only

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace maskctl::scene
