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

int64_t SignedDistanceGrid::lookup_many(const float* p, int64_t n, float* out_values, float* out_grads) const {
  const float inv = 1.0f / voxel;
  const float o0 = origin[0], o1 = origin[1], o2 = origin[2];
  const float u0max = float(dims[0] - 1), u1max = float(dims[1] - 1), u2max = float(dims[2] - 1);
  const int i0max = dims[0] - 2, i1max = dims[1] - 2, i2max = dims[2] - 2;
  const size_t sy = size_t(dims[0]), sz = size_t(dims[0]) * size_t(dims[1]);
  const float* V = values.data();
  int64_t outside = 0;
  for (int64_t n_i = 0; n_i < n; ++n_i) {
    const float* q = p + 3 * n_i;
    float* g = out_grads + 3 * n_i;
    const float u0 = (q[0] - o0) * inv, u1 = (q[1] - o1) * inv, u2 = (q[2] - o2) * inv;
    // Negated comparisons so that NaN takes the careful path too.
    if (!(u0 >= 0 && u1 >= 0 && u2 >= 0 && u0 <= u0max && u1 <= u1max && u2 <= u2max)) {
      outside += lookup(q, out_values + n_i, g);
      continue;
    }
    const int i = std::min(int(u0), i0max), j = std::min(int(u1), i1max), k = std::min(int(u2), i2max);
    const float x = u0 - float(i), y = u1 - float(j), z = u2 - float(k);
    const float* c = V + (size_t(k) * sz + size_t(j) * sy + size_t(i));
    const float v000 = c[0], v100 = c[1], v010 = c[sy], v110 = c[sy + 1];
    const float v001 = c[sz], v101 = c[sz + 1], v011 = c[sz + sy], v111 = c[sz + sy + 1];
    const float d00 = v100 - v000, d10 = v110 - v010, d01 = v101 - v001, d11 = v111 - v011;
    const float c00 = v000 + x * d00, c10 = v010 + x * d10, c01 = v001 + x * d01, c11 = v011 + x * d11;
    const float c0 = c00 + y * (c10 - c00), c1 = c01 + y * (c11 - c01);
    out_values[n_i] = c0 + z * (c1 - c0);
    const float e0 = d00 + y * (d10 - d00), e1 = d01 + y * (d11 - d01);
    g[0] = (e0 + z * (e1 - e0)) * inv;
    g[1] = ((c10 - c00) + z * ((c11 - c01) - (c10 - c00))) * inv;
    g[2] = (c1 - c0) * inv;
  }
  return outside;
}

}  // namespace maskctl::scene
