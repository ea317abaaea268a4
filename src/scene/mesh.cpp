#include "maskctl/scene/mesh.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace maskctl::scene {

Box3 bounds(const TriangleMesh& m) {
  Box3 b;
  float inf = std::numeric_limits<float>::infinity();
  b.min = {inf, inf, inf};
  b.max = {-inf, -inf, -inf};
  for (const auto& v : m.vertices)
    for (int c = 0; c < 3; ++c) b.min[c] = std::min(b.min[c], v[c]), b.max[c] = std::max(b.max[c], v[c]);
  return b;
}

void append(TriangleMesh& into, const TriangleMesh& o) {
  uint32_t base = uint32_t(into.vertices.size());
  into.vertices.insert(into.vertices.end(), o.vertices.begin(), o.vertices.end());
  for (auto f : o.faces) into.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
}

Affine identity_affine() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}; }

TriangleMesh transformed(const TriangleMesh& m, const Affine& a) {
  TriangleMesh r = m;
  for (auto& v : r.vertices) {
    std::array<float, 3> p = v;
    for (int i = 0; i < 3; ++i) v[i] = a[4 * i] * p[0] + a[4 * i + 1] * p[1] + a[4 * i + 2] * p[2] + a[4 * i + 3];
  }
  // A mirroring transform flips winding: restore outward orientation.
  float det = a[0] * (a[5] * a[10] - a[6] * a[9]) - a[1] * (a[4] * a[10] - a[6] * a[8]) + a[2] * (a[4] * a[9] - a[5] * a[8]);
  if (det < 0)
    for (auto& f : r.faces) std::swap(f[1], f[2]);
  return r;
}

std::vector<TriangleMesh> connected_components(const TriangleMesh& m) {
  std::vector<uint32_t> parent(m.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& f : m.faces) {
    uint32_t a = find(f[0]);
    parent[find(f[1])] = a;
    parent[find(f[2])] = a;
  }
  std::vector<int> comp_of_root(m.vertices.size(), -1);
  std::vector<TriangleMesh> out;
  std::vector<int> local(m.vertices.size(), -1);
  for (const auto& f : m.faces) {
    uint32_t r = find(f[0]);
    if (comp_of_root[r] < 0) comp_of_root[r] = int(out.size()), out.emplace_back();
    TriangleMesh& c = out[size_t(comp_of_root[r])];
    std::array<uint32_t, 3> t{};
    for (int k = 0; k < 3; ++k) {
      uint32_t v = f[size_t(k)];
      if (local[v] < 0) local[v] = int(c.vertices.size()), c.vertices.push_back(m.vertices[v]);
      t[size_t(k)] = uint32_t(local[v]);
    }
    c.faces.push_back(t);
  }
  return out;
}

}  // namespace maskctl::scene

namespace maskctl::scene {

bool is_watertight(const TriangleMesh& m) {
  if (m.faces.empty()) return false;
  std::unordered_map<uint64_t, int> uses;
  uses.reserve(m.faces.size() * 2);
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = f[size_t(k)], b = f[size_t((k + 1) % 3)];
      ++uses[std::min(a, b) << 32 | std::max(a, b)];
    }
  return std::all_of(uses.begin(), uses.end(), [](const auto& e) { return e.second == 2; });
}

}  // namespace maskctl::scene
