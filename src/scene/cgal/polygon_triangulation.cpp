#include "maskctl/scene/polygon_triangulation.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Projection_traits_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <deque>

namespace maskctl::scene {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Traits = CGAL::Projection_traits_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, Traits>;
using Fb = CGAL::Constrained_triangulation_face_base_2<Traits, CGAL::Triangulation_face_base_with_info_2<int, Traits>>;
// No_constraint_intersection_tag: a polygon whose edges cross or overlap throws instead of
// getting constructed crossing points, which have no corner of the file to stand for. CGAL's
// triangulate_faces (PMP) constructs them and then dereferences their missing halfedge: a
// self-crossing face from a fuzzed OBJ crashed or hung it.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Traits, CGAL::Triangulation_data_structure_2<Vb, Fb>,
                                                       CGAL::No_constraint_intersection_tag>;

std::vector<std::array<uint32_t, 3>> fan(const std::vector<uint32_t>& c) {
  std::vector<std::array<uint32_t, 3>> t;
  t.reserve(c.size() < 3 ? 0 : c.size() - 2);
  for (size_t k = 1; k + 1 < c.size(); ++k) t.push_back({c[0], c[k], c[k + 1]});
  return t;
}

std::array<double, 3> newell_normal(const std::vector<std::array<float, 3>>& v, const std::vector<uint32_t>& c) {
  std::array<double, 3> n{0, 0, 0};
  for (size_t i = 0; i < c.size(); ++i) {
    const auto &a = v[c[i]], &b = v[c[(i + 1) % c.size()]];
    n[0] += (double(a[1]) - b[1]) * (double(a[2]) + b[2]);
    n[1] += (double(a[2]) - b[2]) * (double(a[0]) + b[0]);
    n[2] += (double(a[0]) - b[0]) * (double(a[1]) + b[1]);
  }
  return n;
}

double turn(const std::array<float, 3>& a, const std::array<float, 3>& b, const std::array<float, 3>& d,
            const std::array<double, 3>& n) {
  const double ux = double(b[0]) - a[0], uy = double(b[1]) - a[1], uz = double(b[2]) - a[2];
  const double wx = double(d[0]) - b[0], wy = double(d[1]) - b[1], wz = double(d[2]) - b[2];
  return (uy * wz - uz * wy) * n[0] + (uz * wx - ux * wz) * n[1] + (ux * wy - uy * wx) * n[2];
}

// Every turn bends the same way about the polygon's normal.
bool convex(const std::vector<std::array<float, 3>>& v, const std::vector<uint32_t>& c, const std::array<double, 3>& n) {
  for (size_t i = 0; i < c.size(); ++i)
    if (turn(v[c[i]], v[c[(i + 1) % c.size()]], v[c[(i + 2) % c.size()]], n) < 0) return false;
  return true;
}

// Faces inside the polygon are those an odd number of its edges away from the outside
// (CGAL's "mark domains" of the 2D polygon-triangulation example, breadth first).
void mark_nesting(Cdt& cdt) {
  for (auto f : cdt.all_face_handles()) f->info() = -1;
  std::deque<std::pair<Cdt::Face_handle, int>> todo{{cdt.infinite_face(), 0}};
  while (!todo.empty()) {
    auto [f, level] = todo.front();
    todo.pop_front();
    if (f->info() != -1) continue;
    f->info() = level;
    for (int i = 0; i < 3; ++i) {
      auto g = f->neighbor(i);
      if (g->info() == -1) todo.emplace_back(g, cdt.is_constrained({f, i}) ? level + 1 : level);
    }
  }
}

}  // namespace

std::vector<std::array<uint32_t, 3>> triangulate_polygon(const std::vector<std::array<float, 3>>& vertices,
                                                         const std::vector<uint32_t>& corners) {
  if (corners.size() <= 3) return fan(corners);
  for (uint32_t c : corners)
    for (float x : vertices[c])
      if (!std::isfinite(x)) return fan(corners);  // the mesh check refuses these; CGAL must not see them
  const auto n = newell_normal(vertices, corners);
  const double n2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
  if (!(n2 > 0) || !std::isfinite(n2) || convex(vertices, corners, n)) return fan(corners);
  std::vector<std::array<uint32_t, 3>> out;
  try {
    Cdt cdt{Traits(K::Vector_3(n[0], n[1], n[2]))};
    std::vector<Cdt::Vertex_handle> vh;
    vh.reserve(corners.size());
    for (uint32_t c : corners) {
      // A corner at a position already inserted merges with it and keeps the first one's index.
      const auto before = cdt.number_of_vertices();
      auto h = cdt.insert(K::Point_3(vertices[c][0], vertices[c][1], vertices[c][2]));
      if (cdt.number_of_vertices() > before) h->info() = c;
      vh.push_back(h);
    }
    for (size_t i = 0; i < vh.size(); ++i) {
      const auto &a = vh[i], &b = vh[(i + 1) % vh.size()];
      if (a != b) cdt.insert_constraint(a, b);
    }
    mark_nesting(cdt);
    for (auto f : cdt.finite_face_handles()) {
      if (f->info() % 2 != 1) continue;
      std::array<uint32_t, 3> t{f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()};
      if (turn(vertices[t[0]], vertices[t[1]], vertices[t[2]], n) < 0) std::swap(t[1], t[2]);
      out.push_back(t);
    }
  } catch (const CGAL::Failure_exception&) {
    return fan(corners);
  } catch (const Cdt::Intersection_of_constraints_exception&) {
    return fan(corners);
  }
  return out.empty() ? fan(corners) : out;
}

}  // namespace maskctl::scene
