#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <memory>

#include "maskctl/scene/mesh_check.hpp"

namespace maskctl::scene {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

struct CgalReference::Impl {
  Mesh mesh;
  std::unique_ptr<Tree> tree;
  std::unique_ptr<CGAL::Side_of_triangle_mesh<Mesh, K>> side;
};

CgalReference::CgalReference(const TriangleMesh& m) : impl_(new Impl) {
  std::vector<Mesh::Vertex_index> vs;
  for (const auto& v : m.vertices) vs.push_back(impl_->mesh.add_vertex(K::Point_3(v[0], v[1], v[2])));
  for (const auto& f : m.faces) impl_->mesh.add_face(vs[f[0]], vs[f[1]], vs[f[2]]);
  impl_->tree = std::make_unique<Tree>(faces(impl_->mesh).first, faces(impl_->mesh).second, impl_->mesh);
  impl_->tree->accelerate_distance_queries();
  impl_->side = std::make_unique<CGAL::Side_of_triangle_mesh<Mesh, K>>(impl_->mesh);
  // Both build their search structures lazily on the first query: build them now, so concurrent
  // queries (the CGAL sign method of the bake) only read.
  if (!m.faces.empty()) {
    (void)impl_->tree->squared_distance(K::Point_3(0, 0, 0));
    (void)(*impl_->side)(K::Point_3(0, 0, 0));
  }
}

CgalReference::~CgalReference() { delete impl_; }

double CgalReference::squared_distance(const std::array<double, 3>& p) const {
  return impl_->tree->squared_distance(K::Point_3(p[0], p[1], p[2]));
}

bool CgalReference::inside(const std::array<double, 3>& p) const {
  return (*impl_->side)(K::Point_3(p[0], p[1], p[2])) == CGAL::ON_BOUNDED_SIDE;
}

}  // namespace maskctl::scene
