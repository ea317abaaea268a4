#include "maskctl/scene/winding_number.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace maskctl::scene {
namespace {

using V = std::array<double, 3>;
V sub(const V& a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V cross(const V& a, const V& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double norm(const V& a) { return std::sqrt(dot(a, a)); }
constexpr int kLeafTriangles = 8;

}  // namespace

double solid_angle(const V& a0, const V& b0, const V& c0, const V& p) {
  const V a = sub(a0, p), b = sub(b0, p), c = sub(c0, p);
  const double la = norm(a), lb = norm(b), lc = norm(c);
  const double num = dot(a, cross(b, c));
  const double den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
  return 2.0 * std::atan2(num, den);
}

WindingNumber::WindingNumber(const TriangleMesh& mesh, double beta) : beta_(beta) {
  tris_.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces) {
    std::array<V, 3> t{};
    for (int k = 0; k < 3; ++k) {
      const auto& v = mesh.vertices[f[size_t(k)]];
      t[size_t(k)] = {double(v[0]), double(v[1]), double(v[2])};
    }
    tris_.push_back(t);
  }
  if (!tris_.empty()) {
    nodes_.reserve(2 * tris_.size() / kLeafTriangles + 2);
    build(0, int(tris_.size()), 0);
    double area = 0;
    for (const auto& t : tris_) area += 0.5 * norm(cross(sub(t[1], t[0]), sub(t[2], t[0])));
    flat_ = norm(nodes_[0].dipole) > 0.99 * area;
  }
}

// Median split on the longest axis of the centroids; each node's dipole is its triangles' area
// vectors summed at their area-weighted centroid (Barill et al., order 1).
int WindingNumber::build(int first, int count, int depth) {
  const int id = int(nodes_.size());
  nodes_.push_back({});
  Node n;
  n.first = first;
  n.count = count;
  double area = 0;
  V lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (int i = first; i < first + count; ++i) {
    const auto& t = tris_[size_t(i)];
    const V av = cross(sub(t[1], t[0]), sub(t[2], t[0]));  // 2 x area vector
    const double A = 0.5 * norm(av);
    for (int k = 0; k < 3; ++k) {
      n.dipole[size_t(k)] += 0.5 * av[size_t(k)];
      const double cen = (t[0][size_t(k)] + t[1][size_t(k)] + t[2][size_t(k)]) / 3.0;
      n.centre[size_t(k)] += A * cen;
      lo[size_t(k)] = std::min(lo[size_t(k)], cen);
      hi[size_t(k)] = std::max(hi[size_t(k)], cen);
    }
    area += A;
  }
  if (area > 0) {
    for (double& c : n.centre) c /= area;
  } else {  // all degenerate: the plain centroid
    n.centre = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  }
  for (int i = first; i < first + count; ++i)
    for (const auto& v : tris_[size_t(i)]) n.radius = std::max(n.radius, norm(sub(v, n.centre)));
  if (count > kLeafTriangles && depth < 60) {
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (hi[size_t(k)] - lo[size_t(k)] > hi[size_t(axis)] - lo[size_t(axis)]) axis = k;
    auto key = [axis](const std::array<V, 3>& t) { return t[0][size_t(axis)] + t[1][size_t(axis)] + t[2][size_t(axis)]; };
    const int half = count / 2;
    std::nth_element(tris_.begin() + first, tris_.begin() + first + half, tris_.begin() + first + count,
                     [&](const auto& x, const auto& y) { return key(x) < key(y); });
    n.left = build(first, half, depth + 1);
    n.right = build(first + half, count - half, depth + 1);
  }
  nodes_[size_t(id)] = n;
  return id;
}

double WindingNumber::operator()(const std::array<float, 3>& pf) const {
  if (nodes_.empty()) return 0;
  const V p{double(pf[0]), double(pf[1]), double(pf[2])};
  double omega = 0;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[size_t(stack[--top])];
    const V d = sub(n.centre, p);
    const double r = norm(d);
    if (r > beta_ * n.radius) {
      omega += dot(n.dipole, d) / (r * r * r);  // a far node as one dipole
    } else if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const auto& t = tris_[size_t(i)];
        omega += solid_angle(t[0], t[1], t[2], p);
      }
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return omega / (4 * M_PI);
}

double WindingNumber::exact(const std::array<float, 3>& pf) const {
  const V p{double(pf[0]), double(pf[1]), double(pf[2])};
  double omega = 0;
  for (const auto& t : tris_) omega += solid_angle(t[0], t[1], t[2], p);
  return omega / (4 * M_PI);
}

bool WindingNumber::inside(const std::array<float, 3>& p) const { return !flat_ && std::abs((*this)(p)) > kInsideThreshold; }

}  // namespace maskctl::scene
