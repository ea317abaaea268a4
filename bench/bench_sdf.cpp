// Issue 3's geometry targets: bake of a 100k-triangle scene at 2 cm over 4 x 3 x 4 m (<= 2 s on
// 2 cores), and lookup throughput with gradient: baked grid vs exact Embree closest point vs
// CGAL AABB tree, all in one run so they compare as ratios.
#include <benchmark/benchmark.h>

#include <ATen/Parallel.h>

#include <algorithm>
#include <random>

#include "maskctl/goals/scene_fields.hpp"
#include "maskctl/core/atomic_file.hpp"
#include "maskctl/scene/bake.hpp"
#include "maskctl/scene/baked_scene.hpp"
#include "maskctl/scene/mesh_io.hpp"
#include "maskctl/scene/embree_scene.hpp"
#include "maskctl/scene/mesh_check.hpp"
#include "maskctl/scene/primitives.hpp"

using namespace maskctl::scene;

namespace {

// ~100k closed triangles over a 4 x 3 x 4 m room: 24 spheres of 2 * 66 * 32 = 4,224 triangles each.
const TriangleMesh& scene_mesh() {
  static TriangleMesh m = [] {
    TriangleMesh all;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> ux(-1.6f, 1.6f), uy(0.4f, 2.4f), ur(0.15f, 0.4f);
    for (int i = 0; i < 24; ++i) {
      Affine a = identity_affine();
      a[3] = ux(rng);
      a[7] = uy(rng);
      a[11] = ux(rng);
      append(all, transformed(make_sphere(ur(rng), 66), a));
    }
    return all;
  }();
  return m;
}

Box3 room() { return Box3{{-2, 0, -2}, {2, 3, 2}}; }

std::vector<float> random_points(size_t n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> ux(-2, 2), uy(0, 3);
  std::vector<float> p(3 * n);
  for (size_t i = 0; i < n; ++i) {
    p[3 * i] = ux(rng);
    p[3 * i + 1] = uy(rng);
    p[3 * i + 2] = ux(rng);
  }
  return p;
}

const SignedDistanceGrid& grid() {
  static SignedDistanceGrid g = [] {
    BakeOptions o;
    o.voxel = 0.02f;
    o.box = room();
    return bake_sdf({{&scene_mesh(), true}}, o);
  }();
  return g;
}

void BM_BakeSdf_100k_2cm(benchmark::State& st) {
  BakeOptions o;
  o.voxel = 0.02f;
  o.box = room();
  o.threads = int(st.range(0));
  for (auto _ : st) {
    auto g = bake_sdf({{&scene_mesh(), true}}, o);
    benchmark::DoNotOptimize(g.values.data());
  }
  st.counters["triangles"] = double(scene_mesh().triangles());
  st.counters["voxels"] = double(grid().values.size());
}
BENCHMARK(BM_BakeSdf_100k_2cm)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();

// Issue 15's load target: a scene of one subdivided 1 m box of N triangles (an OBJ on disk) and a
// floor: read, check, bake, as goal compilation does it (no self-intersection test, the
// obstacles' SDF only) and as `scene check` does it (both). <= 10 s at 1 M, linear in N.
std::filesystem::path scene_with_box(int subdivisions) {
  auto dir = std::filesystem::temp_directory_path() / ("maskctl_bench_load_" + std::to_string(subdivisions));
  std::filesystem::create_directories(dir);
  if (!std::filesystem::exists(dir / "scene.yaml")) {
    write_mesh(dir / "box.obj", make_box(1, 1, 1, subdivisions));
    maskctl::write_text_atomically(dir / "scene.yaml", "objects:\n  - name: floor\n    plane: {size: [6, 6]}\n"
                                                      "  - name: box\n    mesh: box.obj\n    translate: [0, 0.5, 2]\n");
  }
  return dir / "scene.yaml";
}

void BM_LoadCheckBakeScene(benchmark::State& st) {
  const int sub = int(st.range(0));
  const bool full = st.range(1) != 0;  // 1: scene check (self-intersections, full SDF); 0: goal compilation
  auto path = scene_with_box(sub);
  size_t tris = 0;
  for (auto _ : st) {
    Scene s = read_scene(path, full);
    auto b = bake_scene(s, 2, full);
    tris = s.objects[1].mesh.triangles();
    benchmark::DoNotOptimize(b.get());
  }
  st.counters["triangles"] = double(tris);
}
BENCHMARK(BM_LoadCheckBakeScene)->ArgNames({"subdivisions", "scene_check"})->Args({91, 0})->Args({158, 0})->Args({290, 0})
    ->Args({91, 1})->Args({290, 1})->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

// The raw kernel over every point, value and gradient, one thread.
float lookup_all(const SignedDistanceGrid& g, const std::vector<float>& pts) {
  float acc = 0;
  for (size_t i = 0; i < pts.size() / 3; ++i) {
    float v, gr[3];
    g.lookup(&pts[3 * i], &v, gr);
    acc += v + gr[0];
  }
  return acc;
}

// Points shaped as the control optimiser queries them: joints [B, T, 22, 3] of B motions that
// walk through the room (2 cm per frame, joints within a body's reach of the root), so
// consecutive queries are spatially coherent, as they are in use.
std::vector<float> motion_points(int B, int T) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> start(-1.5f, 1.5f), step(-0.02f, 0.02f), off(-0.4f, 0.4f), h(0.0f, 1.8f);
  std::vector<float> p;
  p.reserve(size_t(B) * size_t(T) * 22 * 3);
  for (int b = 0; b < B; ++b) {
    float x = start(rng), z = start(rng);
    float ox[22], oy[22], oz[22];
    for (int j = 0; j < 22; ++j) ox[j] = off(rng), oy[j] = h(rng), oz[j] = off(rng);
    for (int t = 0; t < T; ++t) {
      x = std::clamp(x + step(rng), -1.8f, 1.8f), z = std::clamp(z + step(rng), -1.8f, 1.8f);
      for (int j = 0; j < 22; ++j) p.insert(p.end(), {x + ox[j], oy[j], z + oz[j]});
    }
  }
  return p;
}

void BM_GridLookupWithGradientMotion(benchmark::State& st) {
  at::set_num_threads(int(st.range(0)));
  auto pts = motion_points(64, 196);
  const int64_t n = int64_t(pts.size() / 3);
  torch::Tensor p = torch::from_blob(pts.data(), {64, 196, 22, 3}, torch::kFloat32).clone();
  const auto& g = grid();
  for (auto _ : st) {
    torch::Tensor q = p.clone().requires_grad_(true);
    torch::Tensor d = maskctl::goals::sdf_lookup(g, q);
    d.sum().backward();
    benchmark::DoNotOptimize(q.grad().data_ptr<float>());
  }
  st.SetItemsProcessed(int64_t(st.iterations()) * n);
}
// The same queries through the raw kernel, one thread, no autograd: separates the kernel's cost
// from the tensor and autograd bookkeeping around it.
void BM_GridLookupRawMotion(benchmark::State& st) {
  auto pts = motion_points(64, 196);
  const size_t n = pts.size() / 3;
  const auto& g = grid();
  for (auto _ : st) benchmark::DoNotOptimize(lookup_all(g, pts));
  st.SetItemsProcessed(int64_t(st.iterations()) * int64_t(n));
}
BENCHMARK(BM_GridLookupRawMotion)->Unit(benchmark::kMillisecond)->UseRealTime();

// The batched kernel (lookup_many, what sdf_lookup calls) over the same queries, one thread.
void BM_GridLookupManyMotion(benchmark::State& st) {
  auto pts = motion_points(64, 196);
  const int64_t n = int64_t(pts.size() / 3);
  std::vector<float> v(static_cast<size_t>(n)), gr(3 * static_cast<size_t>(n));
  const auto& g = grid();
  for (auto _ : st) {
    g.lookup_many(pts.data(), n, v.data(), gr.data());
    benchmark::DoNotOptimize(v.data());
  }
  st.SetItemsProcessed(int64_t(st.iterations()) * n);
}
BENCHMARK(BM_GridLookupManyMotion)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK(BM_GridLookupWithGradientMotion)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Grid lookup with gradient through libtorch autograd, uniformly random points over the whole
// 24 MB grid: the cache-hostile worst case.
void BM_GridLookupWithGradient(benchmark::State& st) {
  at::set_num_threads(2);
  const size_t n = size_t(st.range(0));
  auto pts = random_points(n);
  torch::Tensor p = torch::from_blob(pts.data(), {int64_t(n), 3}, torch::kFloat32).clone();
  const auto& g = grid();
  for (auto _ : st) {
    torch::Tensor q = p.clone().requires_grad_(true);
    torch::Tensor d = maskctl::goals::sdf_lookup(g, q);
    d.sum().backward();
    benchmark::DoNotOptimize(q.grad().data_ptr<float>());
  }
  st.SetItemsProcessed(int64_t(st.iterations()) * int64_t(n));
}
BENCHMARK(BM_GridLookupWithGradient)->Arg(1 << 20)->Unit(benchmark::kMillisecond)->UseRealTime();

// The raw grid kernel without autograd bookkeeping, single thread.
void BM_GridLookupRaw(benchmark::State& st) {
  const size_t n = size_t(st.range(0));
  auto pts = random_points(n);
  const auto& g = grid();
  for (auto _ : st) benchmark::DoNotOptimize(lookup_all(g, pts));
  st.SetItemsProcessed(int64_t(st.iterations()) * int64_t(n));
}
BENCHMARK(BM_GridLookupRaw)->Arg(1 << 20)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EmbreeExactClosest(benchmark::State& st) {
  const size_t n = size_t(st.range(0));
  auto pts = random_points(n);
  static EmbreeScene es(scene_mesh());
  for (auto _ : st) {
    float acc = 0;
    for (size_t i = 0; i < n; ++i) acc += es.closest({pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]}).distance;
    benchmark::DoNotOptimize(acc);
  }
  st.SetItemsProcessed(int64_t(st.iterations()) * int64_t(n));
}
BENCHMARK(BM_EmbreeExactClosest)->Arg(1 << 14)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CgalAabbSquaredDistance(benchmark::State& st) {
  const size_t n = size_t(st.range(0));
  auto pts = random_points(n);
  static CgalReference ref(scene_mesh());
  for (auto _ : st) {
    double acc = 0;
    for (size_t i = 0; i < n; ++i) acc += ref.squared_distance({pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]});
    benchmark::DoNotOptimize(acc);
  }
  st.SetItemsProcessed(int64_t(st.iterations()) * int64_t(n));
}
BENCHMARK(BM_CgalAabbSquaredDistance)->Arg(1 << 14)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
