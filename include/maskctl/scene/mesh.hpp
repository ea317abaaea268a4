#pragma once
// A triangle mesh as plain data (libigl style): vertices and faces, metres, Y up.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace maskctl::scene {

struct TriangleMesh {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<uint32_t, 3>> faces;
  size_t triangles() const { return faces.size(); }
};

// Default-constructed: empty (min > max), so "no box given" is distinguishable from a box.
struct Box3 {
  std::array<float, 3> min{1, 1, 1}, max{0, 0, 0};
  bool empty() const { return max[0] < min[0] || max[1] < min[1] || max[2] < min[2]; }
};

Box3 bounds(const TriangleMesh& m);
void append(TriangleMesh& into, const TriangleMesh& other);

// Row-major 3x4 affine transform [R | t].
using Affine = std::array<float, 12>;
Affine identity_affine();
TriangleMesh transformed(const TriangleMesh& m, const Affine& a);

// Splits into parts that share no vertex (furniture made of overlapping closed boxes).
std::vector<TriangleMesh> connected_components(const TriangleMesh& m);
// Every edge in exactly two faces: a part that bounds a volume even where the whole object
// (overlapping boxes, non-manifold where they meet) does not.
bool is_watertight(const TriangleMesh& m);

}  // namespace maskctl::scene
