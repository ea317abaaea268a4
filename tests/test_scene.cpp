#include <gtest/gtest.h>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/scene/mesh_check.hpp"
#include "maskctl/scene/mesh_io.hpp"
#include "maskctl/scene/primitives.hpp"
#include "maskctl/scene/scene_file.hpp"
#include "test_util.hpp"

using namespace maskctl;
using namespace maskctl::scene;

// Signed volume by the divergence theorem: positive for outward-oriented closed meshes.
static double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& f : m.faces) {
    const auto &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
    v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0;
  }
  return v;
}

TEST(Primitives, ClosedOutwardWithAnalyticVolumes) {
  TriangleMesh box = make_box(1, 2, 3, 3), sph = make_sphere(0.5f, 48), cyl = make_cylinder(0.3f, 1.0f, 64);
  EXPECT_NEAR(signed_volume(box), 6.0, 1e-5);
  EXPECT_NEAR(signed_volume(sph), 4.0 / 3.0 * M_PI * 0.125, 0.01);  // inscribed polyhedron: slightly less
  EXPECT_NEAR(signed_volume(cyl), M_PI * 0.09 * 1.0, 0.002);
  for (const auto* m : {&box, &sph, &cyl}) {
    TriangleMesh r;
    auto rep = check_and_repair(*m, r);
    EXPECT_TRUE(rep.closed);
    EXPECT_FALSE(rep.self_intersects);
    EXPECT_TRUE(rep.repairs.empty()) << rep.repairs[0];
  }
  TriangleMesh plane;
  auto rep = check_and_repair(make_plane(2, 2), plane);
  EXPECT_FALSE(rep.closed);
}

TEST(MeshCheck, RepairsFlippedAndDuplicateFaces) {
  TriangleMesh box = make_box(1, 1, 1);
  for (auto& f : box.faces) std::swap(f[1], f[2]);  // inward
  box.faces.push_back(box.faces[0]);                // duplicate
  box.faces.push_back({0, 0, 1});                   // degenerate
  TriangleMesh fixed;
  auto rep = check_and_repair(box, fixed);
  EXPECT_EQ(rep.duplicate_faces, 1u);
  EXPECT_EQ(rep.degenerate_faces, 1u);
  EXPECT_TRUE(rep.closed);
  EXPECT_NEAR(signed_volume(fixed), 1.0, 1e-5);
  EXPECT_GE(rep.repairs.size(), 3u);
}

TEST(MeshCheck, DetectsSelfIntersection) {
  TriangleMesh a = make_box(1, 1, 1), b = make_box(1, 1, 1);
  for (auto& v : b.vertices) v[0] += 0.5f;
  append(a, b);
  TriangleMesh r;
  EXPECT_TRUE(check_and_repair(a, r).self_intersects);
}

TEST(MeshIo, RoundTripAllFormats) {
  auto dir = test::temp_dir("meshio");
  TriangleMesh s = make_sphere(0.4f, 16);
  for (const char* ext : {".obj", ".ply", ".off", ".stl"}) {
    auto p = dir / (std::string("s") + ext);
    write_mesh(p, s);
    TriangleMesh r = read_mesh(p);
    EXPECT_EQ(r.faces.size(), s.faces.size()) << ext;
    EXPECT_NEAR(signed_volume(r), signed_volume(s), 1e-4) << ext;
  }
}

TEST(MeshIo, BadFilesAreClearErrors) {
  auto dir = test::temp_dir("meshbad");
  write_text_atomically(dir / "a.off", "OFF\n999999999 1 0\n0 0 0\n");
  EXPECT_THROW(read_mesh(dir / "a.off"), Error);
  write_text_atomically(dir / "b.obj", "this is not a mesh\n");
  EXPECT_THROW(read_mesh(dir / "b.obj"), Error);
  write_text_atomically(dir / "c.xyz", "1 2 3\n");
  EXPECT_THROW(read_mesh(dir / "c.xyz"), Error);
  EXPECT_THROW(read_mesh(dir / "missing.obj"), Error);
  std::string stl(84, '\0');
  stl[80] = 100;  // claims 100 triangles, holds none
  write_text_atomically(dir / "d.stl", stl);
  try {
    read_mesh(dir / "d.stl");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

TEST(SceneFile, PrimitivesTransformsAndErrors) {
  auto dir = test::temp_dir("scenefile");
  Scene s = parse_scene(
      "voxel: 0.05\nobjects:\n  - name: beam\n    box: {size: [2, 0.2, 0.2]}\n    translate: [0, 1.2, 0]\n"
      "  - name: ball\n    sphere: {radius: 0.5}\n    translate: [3, 0.5, 0]\n    units: cm\n",
      dir / "s.yaml");
  ASSERT_EQ(s.objects.size(), 2u);
  auto b = bounds(s.objects[0].mesh);
  EXPECT_NEAR(b.min[1], 1.1f, 1e-5);
  EXPECT_NEAR(b.max[0], 1.0f, 1e-5);
  EXPECT_FLOAT_EQ(s.bake.voxel, 0.05f);
  auto err = [&](const std::string& y) {
    try {
      parse_scene(y, dir / "bad.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("objects:\n  - bx: {size: [1,1,1]}\n").find("did you mean 'box'"), std::string::npos);
  EXPECT_NE(err("objects:\n  - box: {size: [1,-1,1]}\n").find("bad.yaml:2"), std::string::npos);
  EXPECT_NE(err("objects:\n  - mesh: nothere.obj\n").find("not found"), std::string::npos);
  EXPECT_NE(err("voxel: -1\nobjects: []\n").find("voxel"), std::string::npos);
  EXPECT_NE(err("objects:\n  - box: {size: [1,1,1]}\n    sphere: {radius: 1}\n").find("exactly one"), std::string::npos);
}
