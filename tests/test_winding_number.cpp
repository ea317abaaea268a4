// Inside and outside for meshes that are not watertight: the generalised winding number against
// analytic solid angles, its brute-force sum and CGAL, and baked signs of meshes with holes
// punched into them, flipped triangles and unshared vertices against the closed originals.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "maskctl/scene/bake.hpp"
#include "maskctl/scene/mesh_check.hpp"
#include "maskctl/scene/primitives.hpp"
#include "maskctl/scene/winding_number.hpp"

using namespace maskctl::scene;

namespace {

// The faces of `m` whose centroid is inside the axis box [lo, hi] removed: a hole.
TriangleMesh punched(const TriangleMesh& m, std::array<float, 3> lo, std::array<float, 3> hi) {
  TriangleMesh out;
  out.vertices = m.vertices;
  for (const auto& f : m.faces) {
    bool in = true;
    for (int c = 0; c < 3; ++c) {
      float x = (m.vertices[f[0]][size_t(c)] + m.vertices[f[1]][size_t(c)] + m.vertices[f[2]][size_t(c)]) / 3;
      in = in && x >= lo[size_t(c)] && x <= hi[size_t(c)];
    }
    if (!in) out.faces.push_back(f);
  }
  return out;
}

// Every face reversed with probability `p`, every face given its own three vertices.
TriangleMesh soup_with_flips(const TriangleMesh& m, double p, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution flip(p);
  TriangleMesh out;
  for (const auto& f : m.faces) {
    uint32_t b = uint32_t(out.vertices.size());
    for (int k = 0; k < 3; ++k) out.vertices.push_back(m.vertices[f[size_t(k)]]);
    out.faces.push_back(flip(rng) ? std::array<uint32_t, 3>{b, b + 2, b + 1} : std::array<uint32_t, 3>{b, b + 1, b + 2});
  }
  return out;
}

TriangleMesh lifted_box() {
  TriangleMesh b = make_box(0.8f, 0.6f, 1.0f, 8);
  for (auto& v : b.vertices) v[1] += 0.3f;  // y in [0, 0.6]
  return b;
}

}  // namespace

TEST(WindingNumber, SolidAngleOfAnOctantIsAnEighthOfTheSphere) {
  const double o = solid_angle({1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0});
  EXPECT_NEAR(o, 4 * M_PI / 8, 1e-12);  // the normal (1,1,1) points away from the origin: positive
  EXPECT_NEAR(solid_angle({1, 0, 0}, {0, 0, 1}, {0, 1, 0}, {0, 0, 0}), -o, 1e-12);
  // Seen from far along the normal, a small triangle subtends about area / distance^2.
  EXPECT_NEAR(solid_angle({0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0, 0, -10}), 0.5e-4 / 100, 1e-10);
}

TEST(WindingNumber, HierarchyMatchesTheBruteForceSumAndCgalOnAClosedMesh) {
  TriangleMesh sphere = make_sphere(0.5f, 48);
  WindingNumber wn(sphere);
  CgalReference cgal(sphere);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-0.9f, 0.9f);
  double worst = 0;
  int disagree = 0, inside = 0;
  for (int i = 0; i < 3000; ++i) {
    std::array<float, 3> p{u(rng), u(rng), u(rng)};
    worst = std::max(worst, std::abs(wn(p) - wn.exact(p)));
    if (std::abs(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - 0.5f) < 0.01f) continue;  // the facets are within 1 cm
    const bool ref = cgal.inside({p[0], p[1], p[2]});
    disagree += wn.inside(p) != ref;
    inside += ref;
  }
  EXPECT_LT(worst, 0.025);  // beta 3, first order (the header says why)
  EXPECT_EQ(disagree, 0);
  EXPECT_GT(inside, 150);
  EXPECT_NEAR(wn.exact({0, 0, 0}), 1.0, 1e-9);  // the brute-force sum is exact for a closed mesh
  EXPECT_NEAR(wn({0, 0, 0}), 1.0, 0.02);
  EXPECT_NEAR(wn({3, 0, 0}), 0.0, 0.02);
}

TEST(WindingNumber, BakedSignOfAnOpenBoxMatchesTheClosedOriginal) {
  const TriangleMesh closed = lifted_box();
  // A 0.4 x 0.5 m hole in the bottom, as scans have where the floor hid the object.
  const TriangleMesh open = punched(closed, {-0.2f, -0.01f, -0.25f}, {0.2f, 0.01f, 0.25f});
  ASSERT_LT(open.faces.size(), closed.faces.size());
  TriangleMesh repaired;
  MeshReport rep = check_and_repair(open, repaired);
  ASSERT_FALSE(rep.closed);
  BakeOptions o;
  o.voxel = 0.04f;
  SignedDistanceGrid ref = bake_sdf({{&closed, true}}, o);
  SignedDistanceGrid got = bake_sdf({{&repaired, false}}, o);
  ASSERT_EQ(ref.values.size(), got.values.size());
  int far = 0, agree = 0, deep = 0, deep_agree = 0;
  for (size_t i = 0; i < ref.values.size(); ++i) {
    if (std::abs(ref.values[i]) < 2 * o.voxel) continue;
    ++far;
    agree += (ref.values[i] < 0) == (got.values[i] < 0);
    if (ref.values[i] < -0.1f) ++deep, deep_agree += got.values[i] < 0;
  }
  EXPECT_GT(deep, 20);
  EXPECT_EQ(deep_agree, deep) << "points 10 cm inside the box must read inside through the hole";
  EXPECT_GE(double(agree) / far, 0.99);
  // Unsigned, as the open mesh was before the winding number: no voxel inside at all.
  o.sign = SignMethod::kNone;
  SignedDistanceGrid none = bake_sdf({{&repaired, false}}, o);
  EXPECT_TRUE(std::all_of(none.values.begin(), none.values.end(), [](float v) { return v >= 0; }));
}

TEST(WindingNumber, FlippedTrianglesAndSoupsSignLikeTheClosedOriginal) {
  const TriangleMesh closed = lifted_box();
  BakeOptions o;
  o.voxel = 0.04f;
  SignedDistanceGrid ref = bake_sdf({{&closed, true}}, o);
  // Closed but a third of its faces flipped and no vertex shared; and the same with a hole.
  for (bool hole : {false, true}) {
    TriangleMesh m = soup_with_flips(hole ? punched(closed, {-0.2f, -0.01f, -0.25f}, {0.2f, 0.01f, 0.25f}) : closed, 0.33, 7);
    TriangleMesh repaired;
    MeshReport rep = check_and_repair(m, repaired);
    EXPECT_EQ(rep.closed, !hole);
    SignedDistanceGrid got = bake_sdf({{&repaired, rep.closed}}, o);
    int far = 0, agree = 0;
    for (size_t i = 0; i < ref.values.size(); ++i) {
      if (std::abs(ref.values[i]) < 2 * o.voxel) continue;
      ++far;
      agree += (ref.values[i] < 0) == (got.values[i] < 0);
    }
    EXPECT_GE(double(agree) / far, hole ? 0.99 : 1.0) << (hole ? "with a hole" : "closed");
  }
}

TEST(WindingNumber, AFlatSheetHasNoInside) {
  TriangleMesh plane = make_plane(4, 4, 6);
  BakeOptions o;
  o.voxel = 0.05f;
  SignedDistanceGrid g = bake_sdf({{&plane, false}}, o);
  EXPECT_TRUE(std::all_of(g.values.begin(), g.values.end(), [](float v) { return v >= 0; }));
  EXPECT_TRUE(WindingNumber(plane).encloses_nothing());
  EXPECT_FALSE(WindingNumber(lifted_box()).encloses_nothing());
}
