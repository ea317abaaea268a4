#pragma once
// Baking: scene meshes -> signed distance grid and floor/ceiling height maps, in parallel.
//  1. exact distances in a narrow band around every triangle (closest points kept);
//  2. every other voxel takes the closest point of its nearest band voxel (exact Euclidean
//     distance transform, Felzenszwalb-Huttenlocher, with argmin);
//  3. the sign by the chosen method, per closed object (a point inside any is inside); open
//     objects (holes, soups) take theirs from the generalised winding number (winding_number.hpp).
#include <vector>

#include "maskctl/scene/mesh.hpp"
#include "maskctl/scene/signed_distance_grid.hpp"

namespace maskctl::scene {

enum class SignMethod {
  kRayParity,      // crossings along y columns, per closed object (fast; default); open ones by winding number
  kCgalSide,       // CGAL Side_of_triangle_mesh per voxel of each closed object's box (exact, slower); open ones by winding number
  kWindingNumber,  // the generalised winding number for every object, closed or not (for comparison)
  kNone,           // unsigned distance everywhere
};

struct SdfObject {
  const TriangleMesh* mesh;
  bool closed;  // closed: ray parity or CGAL; open: the winding number
};

struct BakeOptions {
  float voxel = 0.02f;
  float padding = 0.3f;
  Box3 box;             // grid extent; empty() = bounds of all meshes + padding
  SignMethod sign = SignMethod::kRayParity;
  int band_voxels = 2;  // exact distances within this many voxels of each triangle
  int threads = 0;      // 0 = all cores
};

SignedDistanceGrid bake_sdf(const std::vector<SdfObject>& objects, const BakeOptions& opt);
// The grid bake_sdf would make (origin, dims, voxel), without values: its extent, for free.
SignedDistanceGrid sdf_grid_frame(const std::vector<SdfObject>& objects, const BakeOptions& opt);

// A height field over xz: floor (highest surface below probe_y) or ceiling (lowest above).
struct HeightMap {
  std::array<float, 2> origin{0, 0};  // x, z of cell (0, 0)
  float cell = 0.05f;
  std::array<int, 2> dims{0, 0};
  std::vector<float> values;          // +inf (ceiling) / default (floor) where nothing was hit
  float lookup(float x, float z, float* dx, float* dz) const;  // bilinear, clamped at the edges
};

class EmbreeScene;
HeightMap bake_floor(const EmbreeScene& scene, const Box3& box, float cell, float probe_y, float default_floor, int threads = 0);
HeightMap bake_ceiling(const EmbreeScene& scene, const Box3& box, float cell, float probe_y, float none_value, int threads = 0);

}  // namespace maskctl::scene
