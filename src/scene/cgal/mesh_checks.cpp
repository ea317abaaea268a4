#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>

#include "maskctl/core/error.hpp"
#include "maskctl/scene/mesh_check.hpp"

namespace maskctl::scene {
namespace PMP = CGAL::Polygon_mesh_processing;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

static MeshReport check_and_repair_impl(const TriangleMesh& in, TriangleMesh& out, bool check_self) {
  MeshReport r;
  std::vector<K::Point_3> pts;
  for (const auto& v : in.vertices) pts.emplace_back(v[0], v[1], v[2]);
  // Fixed-size polygons: a scan has millions, and a vector each is a heap allocation each.
  std::vector<std::array<size_t, 3>> polys;
  polys.reserve(in.faces.size());
  for (const auto& f : in.faces) {
    if (f[0] >= in.vertices.size() || f[1] >= in.vertices.size() || f[2] >= in.vertices.size()) {
      r.usable = false;
      r.reason = "a face references a vertex that does not exist";
      return r;
    }
    const auto &a = in.vertices[f[0]], &b = in.vertices[f[1]], &c = in.vertices[f[2]];
    double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2], vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || cx * cx + cy * cy + cz * cz < 1e-24) {
      ++r.degenerate_faces;
      continue;
    }
    polys.push_back({f[0], f[1], f[2]});
  }
  // Duplicates (the same three corners in any order): sort the corner sets, keep each one's first.
  {
    std::vector<std::pair<std::array<size_t, 3>, size_t>> keys(polys.size());
    for (size_t i = 0; i < polys.size(); ++i) {
      keys[i] = {polys[i], i};
      std::sort(keys[i].first.begin(), keys[i].first.end());
    }
    std::sort(keys.begin(), keys.end());
    std::vector<bool> drop(polys.size(), false);
    for (size_t i = 1; i < keys.size(); ++i)
      if (keys[i].first == keys[i - 1].first) drop[keys[i].second] = true, ++r.duplicate_faces;
    if (r.duplicate_faces) {
      size_t kept = 0;
      for (size_t i = 0; i < polys.size(); ++i)
        if (!drop[i]) polys[kept++] = polys[i];
      polys.resize(kept);
    }
  }
  if (r.degenerate_faces) r.repairs.push_back("removed " + std::to_string(r.degenerate_faces) + " degenerate faces");
  if (r.duplicate_faces) r.repairs.push_back("removed " + std::to_string(r.duplicate_faces) + " duplicate faces");
  if (polys.empty()) {
    r.usable = false;
    r.reason = "no non-degenerate faces";
    return r;
  }
  PMP::merge_duplicate_points_in_polygon_soup(pts, polys);
  const std::vector<std::array<size_t, 3>> as_read = polys;
  bool orientable = PMP::orient_polygon_soup(pts, polys);
  if (!orientable) {
    r.repairs.push_back("duplicated vertices along non-manifold edges to orient the mesh");
  } else {
    // Scans and exports often wind some faces the other way; say how many had to turn.
    size_t turned = 0;
    for (size_t i = 0; i < polys.size(); ++i) turned += polys[i] != as_read[i];
    if (turned) r.repairs.push_back("turned " + std::to_string(turned) + " faces to agree with their neighbours' winding");
  }
  Mesh m;
  PMP::polygon_soup_to_polygon_mesh(pts, polys, m);
  r.vertices = m.number_of_vertices();
  r.faces = m.number_of_faces();
  r.closed = CGAL::is_closed(m);
  if (r.closed) {
    bool outward = PMP::is_outward_oriented(m);
    if (!outward) {
      PMP::reverse_face_orientations(m);
      r.repairs.push_back("reversed face orientation to point outward");
    }
    r.outward = true;
  } else {
    r.outward = false;
  }
  // Parallel (TBB) where CGAL was linked with it; the answer is the same either way.
  if (check_self) r.self_intersects = PMP::does_self_intersect<CGAL::Parallel_if_available_tag>(m);
  out.vertices.clear();
  out.faces.clear();
  std::vector<uint32_t> remap(m.num_vertices());
  for (auto v : m.vertices()) {
    remap[v.idx()] = uint32_t(out.vertices.size());
    const auto& p = m.point(v);
    out.vertices.push_back({float(p.x()), float(p.y()), float(p.z())});
  }
  for (auto f : m.faces()) {
    std::array<uint32_t, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m))
      if (k < 3) t[size_t(k++)] = remap[v.idx()];
    out.faces.push_back(t);
  }
  return r;
}

// CGAL signals meshes it cannot process with assertion exceptions: report them as refusals.
MeshReport check_and_repair(const TriangleMesh& in, TriangleMesh& out, bool check_self) {
  try {
    return check_and_repair_impl(in, out, check_self);
  } catch (const CGAL::Failure_exception& e) {
    throw Error(std::string("mesh cannot be validated (CGAL: ") + e.message() + "); repair it in a modelling tool");
  }
}

}  // namespace maskctl::scene
