#pragma once
// Closed, outward-oriented primitive meshes (a plane is the open exception), centred at the
// origin before any transform.
#include "maskctl/scene/mesh.hpp"

namespace maskctl::scene {

TriangleMesh make_box(float sx, float sy, float sz, int subdivisions = 1);
TriangleMesh make_sphere(float radius, int segments = 24);
TriangleMesh make_cylinder(float radius, float height, int segments = 24);  // axis along y
TriangleMesh make_plane(float sx, float sz, int subdivisions = 1);          // y = 0, normal +y

}  // namespace maskctl::scene
