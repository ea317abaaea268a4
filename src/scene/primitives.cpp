#include "maskctl/scene/primitives.hpp"

#include <cmath>

namespace maskctl::scene {

namespace {
// A grid of quads on one face of a box: origin o, edge vectors u and v (u x v = outward).
void face_grid(TriangleMesh& m, std::array<float, 3> o, std::array<float, 3> u, std::array<float, 3> v, int n) {
  uint32_t base = uint32_t(m.vertices.size());
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      float a = float(i) / n, b = float(j) / n;
      m.vertices.push_back({o[0] + a * u[0] + b * v[0], o[1] + a * u[1] + b * v[1], o[2] + a * u[2] + b * v[2]});
    }
  auto id = [&](int i, int j) { return base + uint32_t(i * (n + 1) + j); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}
}  // namespace

TriangleMesh make_box(float sx, float sy, float sz, int n) {
  TriangleMesh m;
  float x = sx / 2, y = sy / 2, z = sz / 2;
  face_grid(m, {-x, -y, z}, {sx, 0, 0}, {0, sy, 0}, n);    // +z
  face_grid(m, {x, -y, -z}, {-sx, 0, 0}, {0, sy, 0}, n);   // -z
  face_grid(m, {x, -y, z}, {0, 0, -sz}, {0, sy, 0}, n);    // +x
  face_grid(m, {-x, -y, -z}, {0, 0, sz}, {0, sy, 0}, n);   // -x
  face_grid(m, {-x, y, z}, {sx, 0, 0}, {0, 0, -sz}, n);    // +y
  face_grid(m, {-x, -y, -z}, {sx, 0, 0}, {0, 0, sz}, n);   // -y
  // Merge duplicate corner vertices so the box is one closed manifold.
  std::vector<uint32_t> remap(m.vertices.size());
  TriangleMesh out;
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    uint32_t found = uint32_t(out.vertices.size());
    for (size_t k = 0; k < out.vertices.size(); ++k) {
      const auto& a = out.vertices[k];
      const auto& b = m.vertices[i];
      if (std::abs(a[0] - b[0]) < 1e-6f && std::abs(a[1] - b[1]) < 1e-6f && std::abs(a[2] - b[2]) < 1e-6f) {
        found = uint32_t(k);
        break;
      }
    }
    if (found == out.vertices.size()) out.vertices.push_back(m.vertices[i]);
    remap[i] = found;
  }
  for (auto f : m.faces) out.faces.push_back({remap[f[0]], remap[f[1]], remap[f[2]]});
  return out;
}

TriangleMesh make_sphere(float r, int seg) {
  TriangleMesh m;
  int rings = std::max(3, seg / 2), sectors = std::max(3, seg);
  m.vertices.push_back({0, r, 0});
  for (int i = 1; i < rings; ++i) {
    float th = float(M_PI) * float(i) / float(rings);
    for (int j = 0; j < sectors; ++j) {
      float ph = 2 * float(M_PI) * float(j) / float(sectors);
      m.vertices.push_back({r * std::sin(th) * std::cos(ph), r * std::cos(th), r * std::sin(th) * std::sin(ph)});
    }
  }
  m.vertices.push_back({0, -r, 0});
  uint32_t south = uint32_t(m.vertices.size() - 1);
  auto id = [&](int ring, int j) { return uint32_t(1 + (ring - 1) * sectors + (j % sectors)); };
  for (int j = 0; j < sectors; ++j) m.faces.push_back({0, id(1, j + 1), id(1, j)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < sectors; ++j) {
      m.faces.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  for (int j = 0; j < sectors; ++j) m.faces.push_back({south, id(rings - 1, j), id(rings - 1, j + 1)});
  return m;
}

TriangleMesh make_cylinder(float r, float h, int seg) {
  TriangleMesh m;
  int n = std::max(3, seg);
  float y0 = -h / 2, y1 = h / 2;
  m.vertices.push_back({0, y0, 0});
  m.vertices.push_back({0, y1, 0});
  for (int j = 0; j < n; ++j) {
    float ph = 2 * float(M_PI) * float(j) / float(n);
    m.vertices.push_back({r * std::cos(ph), y0, r * std::sin(ph)});
    m.vertices.push_back({r * std::cos(ph), y1, r * std::sin(ph)});
  }
  auto lo = [&](int j) { return uint32_t(2 + 2 * (j % n)); };
  auto hi = [&](int j) { return uint32_t(3 + 2 * (j % n)); };
  for (int j = 0; j < n; ++j) {
    m.faces.push_back({0, lo(j), lo(j + 1)});
    m.faces.push_back({1, hi(j + 1), hi(j)});
    m.faces.push_back({lo(j), hi(j), hi(j + 1)});
    m.faces.push_back({lo(j), hi(j + 1), lo(j + 1)});
  }
  return m;
}

TriangleMesh make_plane(float sx, float sz, int n) {
  TriangleMesh m;
  face_grid(m, {-sx / 2, 0, sz / 2}, {sx, 0, 0}, {0, 0, -sz}, n);
  return m;
}

}  // namespace maskctl::scene
