#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/scene/mesh_check.hpp"
#include "maskctl/scene/mesh_io.hpp"
#include "maskctl/scene/polygon_triangulation.hpp"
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

// A 1 x 0.8 x 1 box of six quads, one wound the other way, as exporters and scans write them.
// OpenMesh's halfedge mesh dropped triangles of clashing quads without a word; read as a soup,
// every face survives and CGAL turns the odd one round.
TEST(MeshIo, AWronglyWoundQuadKeepsEveryTriangleInEveryFormat) {
  auto dir = test::temp_dir("meshwinding");
  const char* v = "1 0 -0.5\n2 0 -0.5\n2 0.8 -0.5\n1 0.8 -0.5\n1 0 0.5\n2 0 0.5\n2 0.8 0.5\n1 0.8 0.5\n";
  // One-based quads; the first should be 4 3 2 1 to agree with the rest.
  const int quads[6][4] = {{1, 2, 3, 4}, {5, 6, 7, 8}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 4, 8, 7}, {4, 1, 5, 8}};
  std::string obj = "o box\nvt 0 0\nvn 0 1 0\n", off = "OFF\n8 6 0\n" + std::string(v), ply =
      "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 6\nproperty list uchar int vertex_indices\nend_header\n" + std::string(v);
  for (const char* c = v; *c;) {
    const char* e = std::strchr(c, '\n');
    obj += "v " + std::string(c, e) + "\n";
    c = e + 1;
  }
  for (const auto& q : quads) {
    obj += "f " + std::to_string(q[0]) + "/1/1 " + std::to_string(q[1]) + "//1 " + std::to_string(q[2] - 9) + " " + std::to_string(q[3]) + "\n";
    off += "4 " + std::to_string(q[0] - 1) + " " + std::to_string(q[1] - 1) + " " + std::to_string(q[2] - 1) + " " + std::to_string(q[3] - 1) + "\n";
    ply += "4 " + std::to_string(q[0] - 1) + " " + std::to_string(q[1] - 1) + " " + std::to_string(q[2] - 1) + " " + std::to_string(q[3] - 1) + "\n";
  }
  write_text_atomically(dir / "box.obj", obj);  // the third corner counted back from the end
  write_text_atomically(dir / "box.off", off);
  write_text_atomically(dir / "box.ply", ply);
  // Binary STL: a soup of 12 separate triangles (every corner written out), fanned as above.
  const float p[8][3] = {{1, 0, -0.5f}, {2, 0, -0.5f}, {2, 0.8f, -0.5f}, {1, 0.8f, -0.5f}, {1, 0, 0.5f}, {2, 0, 0.5f}, {2, 0.8f, 0.5f}, {1, 0.8f, 0.5f}};
  std::string stl(80, ' ');
  const uint32_t n = 12;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& q : quads)
    for (int k : {1, 2}) {
      const float zero[3] = {0, 0, 0};
      stl.append(reinterpret_cast<const char*>(zero), 12);
      for (int c : {q[0], q[k], q[k + 1]}) stl.append(reinterpret_cast<const char*>(p[c - 1]), 12);
      stl.append(2, '\0');
    }
  write_text_atomically(dir / "box.stl", stl);
  for (const char* name : {"box.obj", "box.off", "box.ply", "box.stl"}) {
    TriangleMesh read = read_mesh(dir / name), fixed;
    EXPECT_EQ(read.faces.size(), 12u) << name;
    MeshReport rep = check_and_repair(read, fixed);
    EXPECT_TRUE(rep.closed) << name;
    EXPECT_FALSE(rep.self_intersects) << name;
    EXPECT_EQ(fixed.faces.size(), 12u) << name;
    EXPECT_NEAR(signed_volume(fixed), 0.8, 1e-5) << name;  // outward, and all of it
    bool turned = false;
    for (const auto& r : rep.repairs) turned |= r.find("turned 2 faces") != std::string::npos || r.find("turned 10 faces") != std::string::npos;
    EXPECT_TRUE(turned) << name << ": " << (rep.repairs.empty() ? "no repairs" : rep.repairs[0]);
  }
}

// Forms real files take that OpenMesh misreads: an OFF comment after the keyword (no faces at all),
// counts on the keyword's line or glued to it (ModelNet), colours after vertices and faces; an OBJ
// with a byte-order mark (its first vertex dropped, every index shifted) or a continued line; an
// ASCII STL in capitals. Each must read as the same 1 x 0.8 x 1 box: volume 0.8 by hand.
TEST(MeshIo, FormsOtherToolsWriteReadAsTheSameBox) {
  auto dir = test::temp_dir("meshforms");
  const float p[8][3] = {{1, 0, -0.5f}, {2, 0, -0.5f}, {2, 0.8f, -0.5f}, {1, 0.8f, -0.5f}, {1, 0, 0.5f}, {2, 0, 0.5f}, {2, 0.8f, 0.5f}, {1, 0.8f, 0.5f}};
  const int quads[6][4] = {{4, 3, 2, 1}, {5, 6, 7, 8}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 4, 8, 7}, {4, 1, 5, 8}};
  auto coords = [&](int i) {
    std::ostringstream o;
    o << p[i][0] << ' ' << p[i][1] << ' ' << p[i][2];
    return o.str();
  };
  auto off_body = [&](const std::string& vertex_tail, const std::string& face_tail) {
    std::string s;
    for (int i = 0; i < 8; ++i) s += coords(i) + vertex_tail + "\n";
    for (const auto& q : quads)
      s += "4 " + std::to_string(q[0] - 1) + " " + std::to_string(q[1] - 1) + " " + std::to_string(q[2] - 1) + " " +
           std::to_string(q[3] - 1) + face_tail + "\n";
    return s;
  };
  std::string obj = "\xEF\xBB\xBF# exported on Windows\n";
  for (int i = 0; i < 8; ++i) obj += "v " + coords(i) + "\n";
  for (const auto& q : quads)
    obj += "f " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " \\\n  " + std::to_string(q[2]) + " " + std::to_string(q[3]) + "\n";
  std::string stl = "SOLID BOX\n";
  for (const auto& q : quads)
    for (int k : {1, 2}) {
      stl += "  FACET NORMAL 0 0 0\n    OUTER LOOP\n";
      for (int c : {q[0], q[k], q[k + 1]}) stl += "      VERTEX " + coords(c - 1) + "\n";
      stl += "    ENDLOOP\n  ENDFACET\n";
    }
  stl += "ENDSOLID BOX\n";
  const std::vector<std::pair<std::string, std::string>> files = {
      {"comment.off", "OFF\n# written by a scanner\n8 6 0 # counts\n" + off_body(" # a vertex", "")},
      {"one_line.off", "OFF 8 6 0\n" + off_body("", "")},
      {"modelnet.off", "OFF8 6 0\n" + off_body("", "")},
      {"colours.off", "COFF\n8 6 12\n" + off_body(" 255 128 0 255", " 200 10 10")},
      {"bom_continued.obj", obj},
      {"capitals.stl", stl},
  };
  for (const auto& [name, text] : files) {
    write_text_atomically(dir / name, text);
    TriangleMesh read = read_mesh(dir / name), fixed;
    EXPECT_EQ(read.faces.size(), 12u) << name;
    MeshReport rep = check_and_repair(read, fixed);
    EXPECT_TRUE(rep.closed) << name;
    EXPECT_NEAR(std::abs(signed_volume(fixed)), 0.8, 1e-5) << name;
  }
  // Still refused, naming the line: a binary OFF, a vertex line short of a coordinate, a face
  // index past the vertices.
  auto error_of = [&](const std::string& name, const std::string& text) {
    write_text_atomically(dir / name, text);
    try {
      read_mesh(dir / name);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("binary.off", "OFF BINARY\n").find("binary OFF is not supported"), std::string::npos);
  std::string e = error_of("short.off", "OFF\n# c\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(e.find("short.off:5"), std::string::npos) << e;
  EXPECT_NE(e.find("three finite coordinates"), std::string::npos) << e;
  e = error_of("index.off", "OFF 3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  EXPECT_NE(e.find("index.off:5"), std::string::npos) << e;
  EXPECT_NE(e.find("0..2"), std::string::npos) << e;
  e = error_of("ends.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(e.find("after 1 of 2 faces"), std::string::npos) << e;
  // PLY: a face past the vertices and a body shorter than its header were dropped or read as
  // garbage faces (OpenMesh reads on past the end); both are refused.
  const std::string ply_head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                               "element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  e = error_of("past.ply", ply_head + "3 0 1 2\n3 0 1 7\n");
  EXPECT_NE(e.find("1 face names vertices outside 0..2"), std::string::npos) << e;
  e = error_of("short.ply", ply_head + "3 0 1 2\n");
  EXPECT_NE(e.find("declares 5 rows"), std::string::npos) << e;
  EXPECT_NE(e.find("4 lines follow"), std::string::npos) << e;
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  bin += std::string(3 * 12, '\0');  // the vertices, and no face: 13 bytes short
  e = error_of("short_bin.ply", bin);
  EXPECT_NE(e.find("need at least 49 bytes but 36 follow"), std::string::npos) << e;
}

// Unsigned area of triangles (m^2): a triangulation that strays outside its polygon covers more.
static double area(const std::vector<std::array<float, 3>>& v, const std::vector<std::array<uint32_t, 3>>& tris) {
  double a = 0;
  for (const auto& f : tris) {
    const auto &p = v[f[0]], &q = v[f[1]], &r = v[f[2]];
    const double ux = q[0] - p[0], uy = q[1] - p[1], uz = q[2] - p[2], wx = r[0] - p[0], wy = r[1] - p[1], wz = r[2] - p[2];
    a += 0.5 * std::sqrt(std::pow(uy * wz - uz * wy, 2) + std::pow(uz * wx - ux * wz, 2) + std::pow(ux * wy - uy * wx, 2));
  }
  return a;
}

// An L-shaped floor of area 3 m^2 written as one hexagon from a corner whose fan crosses the notch
// (the triangle (2,0) (1,1) (1,2) lies half outside): triangulated, it covers 3 m^2 exactly, every
// triangle wound as the file winds it (normals up), and the notch stays empty.
TEST(MeshIo, AConcaveNGonIsTriangulatedInsideItself) {
  const std::vector<std::array<float, 3>> v = {{2, 0, 0}, {2, 0, 1}, {1, 0, 1}, {1, 0, 2}, {0, 0, 2}, {0, 0, 0}};
  std::vector<uint32_t> corners = {0, 5, 4, 3, 2, 1};  // counter-clockwise seen from +y: normal +y
  auto tris = triangulate_polygon(v, corners);
  ASSERT_EQ(tris.size(), 4u);
  EXPECT_NEAR(area(v, tris), 3.0, 1e-6);
  std::vector<std::array<uint32_t, 3>> fanned;
  for (size_t k = 1; k + 1 < corners.size(); ++k) fanned.push_back({corners[0], corners[k], corners[k + 1]});
  EXPECT_GT(area(v, fanned), 3.2);  // the fan the reader used to make covers the notch
  for (const auto& f : tris) {
    const auto &p = v[f[0]], &q = v[f[1]], &r = v[f[2]];
    const double ny = (q[2] - p[2]) * (r[0] - p[0]) - (q[0] - p[0]) * (r[2] - p[2]);
    EXPECT_GT(ny, 0) << "a triangle turned against the polygon's winding";
    const double cx = (p[0] + q[0] + r[0]) / 3, cz = (p[2] + q[2] + r[2]) / 3;
    EXPECT_FALSE(cx > 1 && cz > 1) << "a triangle in the notch";
  }
  // Convex polygons and triangles keep the fan (the same triangles as before).
  EXPECT_EQ(triangulate_polygon(v, {0, 1, 2}), (std::vector<std::array<uint32_t, 3>>{{0, 1, 2}}));
  // Through a file: the same floor as one OBJ face.
  auto dir = test::temp_dir("ngon");
  write_text_atomically(dir / "floor.obj", "v 2 0 0\nv 2 0 1\nv 1 0 1\nv 1 0 2\nv 0 0 2\nv 0 0 0\nf 1 6 5 4 3 2\n");
  TriangleMesh m = read_mesh(dir / "floor.obj");
  EXPECT_EQ(m.faces.size(), 4u);
  EXPECT_NEAR(area(m.vertices, m.faces), 3.0, 1e-6);
}

// The polygons a fuzzed OBJ reached CGAL's triangulate_faces with: it hung on the first (an edge
// through another corner) and crashed on crossing edges. Each is now triangles of its own corners.
TEST(MeshIo, APolygonThatTouchesItselfOrRepeatsACornerIsTriangulatedInsideItself) {
  // Corners 1-2-3 and 3-4-0 are two triangles meeting at corner 3, which edge 0-1 runs through.
  const std::vector<std::array<float, 3>> touch = {{2, 0, 2}, {0, 0, 0}, {2, 0, 0}, {1, 0, 1}, {0, 0, 1}};
  auto tris = triangulate_polygon(touch, {0, 1, 2, 3, 4});
  ASSERT_EQ(tris.size(), 2u);
  EXPECT_NEAR(std::abs(area(touch, tris)), 1.0 + 0.5, 1e-6);  // by hand: 2*1/2 + (1*1)/2
  // An L with a corner given twice (consecutive, then as a second vertex at the same place):
  // the same 4 triangles of area 3 as without the repeat, none in the notch.
  std::vector<std::array<float, 3>> l = {{2, 0, 0}, {2, 0, 1}, {1, 0, 1}, {1, 0, 2}, {0, 0, 2}, {0, 0, 0}, {0, 0, 2}};
  for (const std::vector<uint32_t>& c : {std::vector<uint32_t>{0, 5, 5, 4, 3, 2, 1}, std::vector<uint32_t>{0, 5, 4, 6, 3, 2, 1}}) {
    tris = triangulate_polygon(l, c);
    ASSERT_EQ(tris.size(), 4u);
    EXPECT_NEAR(area(l, tris), 3.0, 1e-6);
    for (const auto& f : tris) {
      EXPECT_NE(f[0], f[1]);
      EXPECT_NE(f[1], f[2]);
      EXPECT_NE(f[0], f[2]);
    }
  }
  // Crossing edges (a bow tie with a cap) have no inside CGAL can mark: fanned, corners only.
  const std::vector<std::array<float, 3>> cross = {{0, 0, 0}, {2, 0, 2}, {2, 0, 0}, {0, 0, 2}, {1, 0, 3}};
  tris = triangulate_polygon(cross, {0, 1, 2, 3, 4});
  EXPECT_EQ(tris.size(), 3u);
  for (const auto& f : tris)
    for (uint32_t k : f) EXPECT_LT(k, cross.size());
  // Through a file, as the fuzzer gave it.
  auto dir = test::temp_dir("touch");
  write_text_atomically(dir / "touch.obj", "v 2 0 2\nv 0 0 0\nv 2 0 0\nv 1 0 1\nv 0 0 1\nf 1 2 3 4 5\n");
  EXPECT_EQ(read_mesh(dir / "touch.obj").faces.size(), 2u);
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
