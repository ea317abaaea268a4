#include <gtest/gtest.h>

#include <limits>
#include <random>

#ifdef MASKCTL_TEST_TORCH
#include "maskctl/goals/scene_fields.hpp"
#endif
#include "maskctl/core/error.hpp"
#include "maskctl/scene/bake.hpp"
#include "maskctl/scene/embree_scene.hpp"
#include "maskctl/scene/mesh_check.hpp"
#include "maskctl/scene/primitives.hpp"

using namespace maskctl;
using namespace maskctl::scene;

static TriangleMesh moved(TriangleMesh m, float x, float y, float z) {
  for (auto& v : m.vertices) v[0] += x, v[1] += y, v[2] += z;
  return m;
}

static double box_sdf(const std::array<float, 3>& p, const std::array<float, 3>& c, const std::array<float, 3>& h) {
  double q[3], outside = 0, inside = -1e9;
  for (int i = 0; i < 3; ++i) q[i] = std::abs(p[size_t(i)] - c[size_t(i)]) - h[size_t(i)];
  for (int i = 0; i < 3; ++i) outside += std::max(q[i], 0.0) * std::max(q[i], 0.0), inside = std::max(inside, q[i]);
  return std::sqrt(outside) + std::min(inside, 0.0);
}

TEST(Sdf, ExactQueriesMatchCgalAabbTree) {
  TriangleMesh m = make_sphere(0.5f, 40);
  append(m, moved(make_box(0.6f, 0.4f, 0.8f, 4), 1.0f, 0.1f, -0.2f));
  EmbreeScene es(m);
  CgalReference ref(m);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.5f, 2.5f);
  double worst = 0;
  for (int i = 0; i < 10000; ++i) {
    std::array<float, 3> p{u(rng), u(rng) * 0.6f, u(rng) * 0.6f};
    double d = es.closest(p).distance;
    double r = std::sqrt(ref.squared_distance({p[0], p[1], p[2]}));
    worst = std::max(worst, std::abs(d - r));
  }
  EXPECT_LE(worst, 1e-5);
}

// Embree asserts (aborts the process) on a NaN query; every query refuses one instead.
TEST(Sdf, ANonFiniteQueryIsAnErrorNotAnAbort) {
  EmbreeScene es(make_sphere(0.5f, 8));
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  EXPECT_THROW(es.closest({nan, 0, 0}), Error);
  EXPECT_THROW(es.ray({0, inf, 0}, {0, 1, 0}), Error);
  EXPECT_THROW(es.ray({0, 0, 0}, {0, nan, 0}), Error);
  EXPECT_THROW(es.inside_parity({0, 0, nan}), Error);
  EXPECT_NEAR(es.closest({1, 0, 0}).distance, 0.5, 0.05);  // a finite one still answers
}

TEST(Sdf, InsideTestsAgreeWithCgalSideOfTriangleMesh) {
  TriangleMesh m = make_sphere(0.5f, 32);
  EmbreeScene es(m);
  CgalReference ref(m);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-0.7f, 0.7f);
  int disagree = 0;
  for (int i = 0; i < 5000; ++i) {
    std::array<float, 3> p{u(rng), u(rng), u(rng)};
    if (es.closest(p).distance < 1e-4f) continue;
    disagree += es.inside_parity(p) != ref.inside({p[0], p[1], p[2]});
  }
  EXPECT_EQ(disagree, 0);
}

TEST(Sdf, RayParityAndCgalSignMethodsAgreeAwayFromTheSurface) {
  TriangleMesh torusish = moved(make_box(0.8f, 0.5f, 0.6f, 3), 0.1f, 0.25f, 0.f);
  TriangleMesh sph = moved(make_sphere(0.3f, 40), 0.9f, 0.3f, 0.2f);
  BakeOptions o;
  o.voxel = 0.05f;
  SignedDistanceGrid a = bake_sdf({{&torusish, true}, {&sph, true}}, o);
  o.sign = SignMethod::kCgalSide;
  SignedDistanceGrid b = bake_sdf({{&torusish, true}, {&sph, true}}, o);
  ASSERT_EQ(a.values.size(), b.values.size());
  int differ = 0, inside = 0;
  for (size_t i = 0; i < a.values.size(); ++i) {
    EXPECT_FLOAT_EQ(std::abs(a.values[i]), std::abs(b.values[i]));
    if (std::abs(a.values[i]) > 1e-3f) differ += (a.values[i] < 0) != (b.values[i] < 0);
    inside += b.values[i] < 0;
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(inside, 100);
}

TEST(Sdf, GridWithinHalfVoxelDiagonalOfAnalyticBoxAndSphere) {
  TriangleMesh box = moved(make_box(1.0f, 0.6f, 0.8f, 2), 0.2f, 0.3f, 0.0f);
  TriangleMesh sph = moved(make_sphere(0.4f, 96), 1.5f, 0.4f, 0.0f);
  BakeOptions o;
  o.voxel = 0.04f;
  o.padding = 0.3f;
  SignedDistanceGrid g = bake_sdf({{&box, true}, {&sph, true}}, o);
  std::mt19937 rng(3);
  auto bb = g.box();
  std::uniform_real_distribution<float> ux(bb.min[0], bb.max[0]), uy(bb.min[1], bb.max[1]), uz(bb.min[2], bb.max[2]);
  double worst = 0;
  const double half_diag = 0.5 * std::sqrt(3.0) * o.voxel;
  int wrong_sign = 0;
  for (int i = 0; i < 20000; ++i) {
    std::array<float, 3> p{ux(rng), uy(rng), uz(rng)};
    double a = box_sdf(p, {0.2f, 0.3f, 0.0f}, {0.5f, 0.3f, 0.4f});
    double s = std::sqrt((p[0] - 1.5) * (p[0] - 1.5) + (p[1] - 0.4) * (p[1] - 0.4) + p[2] * p[2]) - 0.4;
    double exact = std::min(a, s);
    float v;
    g.lookup(p.data(), &v, nullptr);
    if (std::abs(v - exact) > worst && std::getenv("MASKCTL_DEBUG_SDF")) std::printf("p %f %f %f exact %f grid %f\n", p[0], p[1], p[2], exact, v);
    worst = std::max(worst, std::abs(v - exact));
    if (std::abs(exact) > half_diag) wrong_sign += (v < 0) != (exact < 0);
  }
  EXPECT_LE(worst, half_diag);
  EXPECT_EQ(wrong_sign, 0);
}

// lookup_many (the hoisted batch kernel) against lookup (the per-point reference) on points inside,
// on the faces of, and outside the grid.
TEST(Sdf, BatchLookupEqualsPointLookupInsideOnTheBoundaryAndOutside) {
  TriangleMesh box = moved(make_box(1.0f, 0.6f, 0.8f, 2), 0.2f, 0.3f, 0.0f);
  BakeOptions o;
  o.voxel = 0.05f;
  SignedDistanceGrid g = bake_sdf({{&box, true}}, o);
  auto bb = g.box();
  std::mt19937 rng(11);
  std::vector<float> pts;
  for (int i = 0; i < 5000; ++i)
    for (int c = 0; c < 3; ++c) {
      const float span = bb.max[c] - bb.min[c];
      std::uniform_real_distribution<float> u(bb.min[c] - 0.2f * span, bb.max[c] + 0.2f * span);
      pts.push_back(u(rng));
    }
  for (int c = 0; c < 3; ++c) {  // exactly on the grid's faces and corners
    pts.insert(pts.end(), {bb.min[0], bb.min[1], bb.min[2]});
    pts.insert(pts.end(), {bb.max[0], bb.max[1], bb.max[2]});
    std::array<float, 3> mid{0.5f * (bb.min[0] + bb.max[0]), 0.5f * (bb.min[1] + bb.max[1]), 0.5f * (bb.min[2] + bb.max[2])};
    mid[c] = bb.max[c];
    pts.insert(pts.end(), mid.begin(), mid.end());
  }
  const int64_t n = int64_t(pts.size() / 3);
  std::vector<float> v(static_cast<size_t>(n)), gr(3 * static_cast<size_t>(n));
  const int64_t outside = g.lookup_many(pts.data(), n, v.data(), gr.data());
  int64_t expected_outside = 0, inside = 0;
  for (int64_t i = 0; i < n; ++i) {
    float rv, rg[3];
    expected_outside += g.lookup(&pts[3 * size_t(i)], &rv, rg);
    inside += rv < 0;
    EXPECT_NEAR(v[size_t(i)], rv, 1e-5f * (1 + std::abs(rv))) << i;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(gr[3 * size_t(i) + size_t(c)], rg[c], 1e-4f * (1 + std::abs(rg[c]))) << i << "," << c;
  }
  EXPECT_EQ(outside, expected_outside);
  EXPECT_GT(outside, 1000);  // both paths are exercised
  EXPECT_GT(inside, 100);
}

#ifdef MASKCTL_TEST_TORCH
TEST(Sdf, TorchLookupGradientMatchesFiniteDifferences) {
  TriangleMesh sph = make_sphere(0.5f, 48);
  BakeOptions o;
  o.voxel = 0.05f;
  SignedDistanceGrid g = bake_sdf({{&sph, true}}, o);
  torch::Tensor p = torch::tensor({0.312f, 0.123f, -0.207f, 0.071f, 0.663f, 0.114f, 2.0f, 0.113f, 0.217f}).view({3, 3}).requires_grad_(true);
  int64_t outside = 0;
  torch::Tensor v = goals::sdf_lookup(g, p, &outside);
  EXPECT_EQ(outside, 1);  // the third point is outside the grid: counted
  v.sum().backward();
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < 3; ++c) {
      float h = 1e-3f, a[3], b[3], va, vb;
      for (int k = 0; k < 3; ++k) a[k] = b[k] = p[i][k].item<float>();
      a[c] += h, b[c] -= h;
      g.lookup(a, &va, nullptr);
      g.lookup(b, &vb, nullptr);
      EXPECT_NEAR(p.grad()[i][c].item<float>(), (va - vb) / (2 * h), 2e-3) << i << "," << c;
    }
  // Outside the grid the value keeps growing continuously with the distance to the grid.
  float far1[3] = {3.f, 0.f, 0.f}, far2[3] = {4.f, 0.f, 0.f}, v1, v2;
  g.lookup(far1, &v1, nullptr);
  g.lookup(far2, &v2, nullptr);
  EXPECT_NEAR(v2 - v1, 1.0f, 1e-4);
}

// A wall 0.4 m thick (x in 0.25..0.65) and a body at x = 0: a hand past the wall's middle is
// nearer the far face, so the plain gradient points away from the body; the escaping one points
// back toward the body, horizontally, with the same values. Outside the wall, and short of the
// middle, both agree.
TEST(Sdf, EscapingLookupLeadsALimbInAThinWallBackTowardTheBody) {
  TriangleMesh wall = moved(make_box(0.4f, 2.0f, 2.0f, 2), 0.45f, 1.0f, 0.0f);
  BakeOptions o;
  o.voxel = 0.02f;
  SignedDistanceGrid g = bake_sdf({{&wall, true}}, o);
  torch::Tensor p = torch::tensor({0.55f, 1.2f, 0.1f,    // inside, nearer the far face
                                   0.30f, 1.2f, 0.1f,    // inside, nearer the near face
                                   0.80f, 1.2f, 0.1f})   // outside, beyond the wall
                        .view({3, 3});
  torch::Tensor anchor = torch::tensor({0.0f, 0.9f, 0.1f}).view({1, 3});
  torch::Tensor a = p.clone().requires_grad_(true), b = p.clone().requires_grad_(true);
  torch::Tensor va = goals::sdf_lookup(g, a), vb = goals::sdf_lookup_escaping_toward(g, b, anchor);
  EXPECT_TRUE(torch::allclose(va, vb));
  EXPECT_NEAR(va[0].item<float>(), -0.10f, 0.011f);  // 0.10 m from the far face
  va.sum().backward();
  vb.sum().backward();
  EXPECT_GT(a.grad()[0][0].item<float>(), 0.9f);  // plain: out through the far face (+x)
  EXPECT_NEAR(b.grad()[0][0].item<float>(), -1.0f, 1e-5);  // escaping: back toward the body (-x)
  EXPECT_NEAR(b.grad()[0][1].item<float>(), 0.0f, 1e-6);   // horizontally
  for (int i : {1, 2})
    for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(a.grad()[i][c].item<float>(), b.grad()[i][c].item<float>()) << i << "," << c;
  EXPECT_LT(a.grad()[1][0].item<float>(), -0.9f);  // near face: toward the body already
}

#endif

TEST(Sdf, HeightMapsFromRays) {
  TriangleMesh floor = make_plane(4, 4);
  TriangleMesh beam = moved(make_box(4, 0.2f, 0.3f), 0, 1.3f, 0);
  TriangleMesh all = floor;
  append(all, beam);
  EmbreeScene es(all);
  Box3 box{{-2, 0, -2}, {2, 2, 2}};
  HeightMap c = bake_ceiling(es, box, 0.05f, 1.0f, 1e4f, 1), f = bake_floor(es, box, 0.05f, 0.5f, -1.f, 1);
  EXPECT_NEAR(c.lookup(0.0f, 0.0f, nullptr, nullptr), 1.2f, 1e-4);
  EXPECT_GT(c.lookup(0.0f, 1.0f, nullptr, nullptr), 1e3f);  // no beam there
  EXPECT_NEAR(f.lookup(0.3f, 0.7f, nullptr, nullptr), 0.0f, 1e-5);
}

// Two 1 m boxes 2 km apart at a 1 cm voxel: 2001.6 x 1.6 x 1.6 m with the 0.3 m padding, about 5e9
// voxels, past the 2^31 limit. The error says the extent so that a user sees the stray object.
TEST(Sdf, AGridTooLargeToBakeIsRefusedWithTheScenesExtent) {
  TriangleMesh a = make_box(1, 1, 1), b = moved(make_box(1, 1, 1), 2000, 0, 0);
  BakeOptions opt;
  opt.voxel = 0.01f;
  try {
    sdf_grid_frame({{&a, true}, {&b, true}}, opt);
    FAIL() << "baked";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is too large: the scene spans 2002 x 1.6 x 1.6 m"), std::string::npos) << e.what();
  }
}
