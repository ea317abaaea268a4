#include "maskctl/scene/signed_distance_grid.hpp"

#include <algorithm>
#include <cmath>

namespace maskctl::scene {

Box3 SignedDistanceGrid::box() const {
  Box3 b;
  for (int c = 0; c < 3; ++c) b.min[c] = origin[c], b.max[c] = origin[c] + voxel * float(dims[c] - 1);
  return b;
}

float outside_distance(const Box3& b, const float* p, float* nearest) {
  float d2 = 0;
  for (int c = 0; c < 3; ++c) {
    nearest[c] = std::clamp(p[c], b.min[c], b.max[c]);
    d2 += (p[c] - nearest[c]) * (p[c] - nearest[c]);
  }
  return std::sqrt(d2);
}

bool SignedDistanceGrid::lookup(const float* p, float* value, float* grad) const {
  float q[3];
  float out = outside_distance(box(), p, q);
  float g[3];
  int i0[3];
  float t[3];
  for (int c = 0; c < 3; ++c) {
    float u = (q[c] - origin[c]) / voxel;
    int i = std::min(int(std::floor(u)), dims[c] - 2);
    i = std::max(i, 0);
    i0[c] = i;
    t[c] = u - float(i);
  }
  float v[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int cc = 0; cc < 2; ++cc) v[a][b][cc] = at(i0[0] + a, i0[1] + b, i0[2] + cc);
  float x = t[0], y = t[1], z = t[2];
  auto lerp = [](float a, float b, float s) { return a + s * (b - a); };
  float c00 = lerp(v[0][0][0], v[1][0][0], x), c10 = lerp(v[0][1][0], v[1][1][0], x);
  float c01 = lerp(v[0][0][1], v[1][0][1], x), c11 = lerp(v[0][1][1], v[1][1][1], x);
  float c0 = lerp(c00, c10, y), c1 = lerp(c01, c11, y);
  float val = lerp(c0, c1, z);
  // Exact derivatives of the trilinear interpolant.
  g[0] = ((1 - y) * (1 - z) * (v[1][0][0] - v[0][0][0]) + y * (1 - z) * (v[1][1][0] - v[0][1][0]) +
          (1 - y) * z * (v[1][0][1] - v[0][0][1]) + y * z * (v[1][1][1] - v[0][1][1])) / voxel;
  g[1] = ((1 - z) * (lerp(v[0][1][0], v[1][1][0], x) - lerp(v[0][0][0], v[1][0][0], x)) +
          z * (lerp(v[0][1][1], v[1][1][1], x) - lerp(v[0][0][1], v[1][0][1], x))) / voxel;
  g[2] = (c1 - c0) / voxel;
  bool outside = out > 0;
  if (outside) {
    val += out;
    for (int c = 0; c < 3; ++c) {
      bool clamped = p[c] != q[c];
      g[c] = clamped ? (p[c] - q[c]) / out : g[c];
    }
  }
  *value = val;
  if (grad)
    for (int c = 0; c < 3; ++c) grad[c] = g[c];
  return outside;
}

}  // namespace maskctl::scene
