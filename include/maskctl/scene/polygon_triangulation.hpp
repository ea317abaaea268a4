#pragma once
// Triangles of one polygon of a mesh file. Exporters write n-gons, and a concave one (an L-shaped
// floor, a wall notched for a door) fanned from its first corner covers ground it does not have.
// Triangles and convex polygons are fanned; a concave polygon goes to CGAL's constrained Delaunay
// triangulation in the polygon's plane (behind this plain interface), inside faces kept by parity.
#include <array>
#include <cstdint>
#include <vector>

namespace maskctl::scene {

// `corners` index `vertices`, in the file's winding order; every triangle keeps that winding.
// Corners at one place merge (the first one's index is kept), so a polygon that touches itself
// splits there; one whose edges cross or overlap, or with a non-finite corner, is fanned.
std::vector<std::array<uint32_t, 3>> triangulate_polygon(const std::vector<std::array<float, 3>>& vertices,
                                                         const std::vector<uint32_t>& corners);

}  // namespace maskctl::scene
