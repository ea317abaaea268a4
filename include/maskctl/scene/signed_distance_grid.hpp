#pragma once
// A baked signed distance field on a regular grid (negative inside), with trilinear lookup and
// its exact gradient. Points outside the grid get a continuous extension: the value at the
// nearest grid point plus the distance to it, and are counted, never silently clamped.
#include <array>
#include <cstdint>
#include <vector>

#include "maskctl/scene/mesh.hpp"

namespace maskctl::scene {

struct SignedDistanceGrid {
  std::array<float, 3> origin{0, 0, 0};  // centre of voxel (0,0,0)
  float voxel = 0.02f;
  std::array<int, 3> dims{0, 0, 0};      // nx, ny, nz; x varies fastest
  std::vector<float> values;

  size_t index(int i, int j, int k) const { return (size_t(k) * size_t(dims[1]) + size_t(j)) * size_t(dims[0]) + size_t(i); }
  float at(int i, int j, int k) const { return values[index(i, j, k)]; }
  Box3 box() const;  // spanned by voxel centres
  // Value at p, gradient into grad (if not null); returns true when p lies outside the grid.
  bool lookup(const float* p, float* value, float* grad) const;
  // lookup() over n points [n, 3] into values [n] and grads [n, 3]; returns how many lay outside.
  // The optimiser's hot path: the grid's constants are hoisted out of the loop and points inside
  // the grid take a branch-light path (one base index, fixed corner offsets); points outside
  // fall back to lookup(). Same values as lookup() to float rounding.
  int64_t lookup_many(const float* p, int64_t n, float* values, float* grads) const;
};

// Distance of p outside an axis-aligned box (0 inside) and the box point nearest to it.
float outside_distance(const Box3& b, const float* p, float* nearest);

}  // namespace maskctl::scene
