#pragma once
// The one wrapper around Embree 3 (a move to Embree 4 changes this header's .cpp only):
// closest-point queries for unsigned distance, ray casts for floor and ceiling heights and
// for inside tests by ray parity. Immutable after construction; thread-safe queries.
#include <array>
#include <memory>
#include <vector>

#include "maskctl/scene/mesh.hpp"

namespace maskctl::scene {

struct ClosestPoint {
  float distance = 0;
  std::array<float, 3> point{0, 0, 0};
  uint32_t triangle = 0;
};

class EmbreeScene {
 public:
  explicit EmbreeScene(const TriangleMesh& mesh);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Closest surface point within max_radius (infinite by default; a finite radius is much faster).
  // Returns distance = +inf when nothing is within the radius.
  ClosestPoint closest(const std::array<float, 3>& p, float max_radius = -1) const;
  // Distance along dir to the first hit, or +inf.
  float ray(const std::array<float, 3>& origin, const std::array<float, 3>& dir, float tmax = 1e30f) const;
  // All hit distances along a ray, sorted (for parity and column scans).
  std::vector<float> all_hits(const std::array<float, 3>& origin, const std::array<float, 3>& dir, float tmax = 1e30f) const;
  // Inside by parity of crossings, majority of three axis-aligned rays (robust to grazing hits).
  bool inside_parity(const std::array<float, 3>& p) const;
  const TriangleMesh& mesh() const { return mesh_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  TriangleMesh mesh_;
};

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
std::array<float, 3> closest_on_triangle(const std::array<float, 3>& p, const std::array<float, 3>& a,
                                         const std::array<float, 3>& b, const std::array<float, 3>& c);

}  // namespace maskctl::scene
