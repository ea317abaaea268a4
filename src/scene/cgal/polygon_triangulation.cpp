#include "maskctl/scene/polygon_triangulation.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Surface_mesh.h>

namespace maskctl::scene {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

std::vector<std::array<uint32_t, 3>> fan(const std::vector<uint32_t>& c) {
  std::vector<std::array<uint32_t, 3>> t;
  t.reserve(c.size() < 3 ? 0 : c.size() - 2);
  for (size_t k = 1; k + 1 < c.size(); ++k) t.push_back({c[0], c[k], c[k + 1]});
  return t;
}

// Every turn bends the same way about the polygon's Newell normal.
bool convex(const std::vector<std::array<float, 3>>& v, const std::vector<uint32_t>& c) {
  const size_t n = c.size();
  double nx = 0, ny = 0, nz = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto &a = v[c[i]], &b = v[c[(i + 1) % n]];
    nx += (double(a[1]) - b[1]) * (double(a[2]) + b[2]);
    ny += (double(a[2]) - b[2]) * (double(a[0]) + b[0]);
    nz += (double(a[0]) - b[0]) * (double(a[1]) + b[1]);
  }
  for (size_t i = 0; i < n; ++i) {
    const auto &a = v[c[i]], &b = v[c[(i + 1) % n]], &d = v[c[(i + 2) % n]];
    const double ux = double(b[0]) - a[0], uy = double(b[1]) - a[1], uz = double(b[2]) - a[2];
    const double wx = double(d[0]) - b[0], wy = double(d[1]) - b[1], wz = double(d[2]) - b[2];
    const double turn = (uy * wz - uz * wy) * nx + (uz * wx - ux * wz) * ny + (ux * wy - uy * wx) * nz;
    if (turn < 0) return false;
  }
  return true;
}

}  // namespace

std::vector<std::array<uint32_t, 3>> triangulate_polygon(const std::vector<std::array<float, 3>>& vertices,
                                                         const std::vector<uint32_t>& corners) {
  if (corners.size() <= 3 || convex(vertices, corners)) return fan(corners);
  Mesh m;
  std::vector<Mesh::Vertex_index> vi;
  vi.reserve(corners.size());
  for (uint32_t c : corners) vi.push_back(m.add_vertex(K::Point_3(vertices[c][0], vertices[c][1], vertices[c][2])));
  if (m.add_face(vi) == Mesh::null_face()) return fan(corners);
  try {
    if (!CGAL::Polygon_mesh_processing::triangulate_faces(m)) return fan(corners);
  } catch (const CGAL::Failure_exception&) {
    return fan(corners);
  }
  std::vector<std::array<uint32_t, 3>> out;
  out.reserve(m.number_of_faces());
  for (auto f : m.faces()) {
    std::array<uint32_t, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m))
      if (k < 3) t[size_t(k++)] = corners[v.idx()];
    if (k == 3) out.push_back(t);
  }
  return out.size() == corners.size() - 2 ? out : fan(corners);
}

}  // namespace maskctl::scene
