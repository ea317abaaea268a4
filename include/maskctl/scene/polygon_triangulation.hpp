#pragma once
// Triangles of one polygon of a mesh file. Exporters write n-gons, and a concave one (an L-shaped
// floor, a wall notched for a door) fanned from its first corner covers ground it does not have.
// Triangles and convex polygons are fanned; a concave polygon goes to CGAL's triangulate_faces
// (a constrained Delaunay triangulation in the polygon's plane, behind this plain interface).
#include <array>
#include <cstdint>
#include <vector>

namespace maskctl::scene {

// `corners` index `vertices`, in the file's winding order; every triangle keeps that winding.
// A polygon CGAL cannot triangulate (corners that repeat, a polygon that crosses itself) is fanned.
std::vector<std::array<uint32_t, 3>> triangulate_polygon(const std::vector<std::array<float, 3>>& vertices,
                                                         const std::vector<uint32_t>& corners);

}  // namespace maskctl::scene
