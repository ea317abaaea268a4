#pragma once
// Inside and outside for meshes that are not watertight (METHOD.md 7.1): the generalised
// winding number of Jacobson, Kavan and Sorkine-Hornung 2013, w(p) = sum over triangles of the
// signed solid angle / 4 pi (~1 inside, ~0 outside, degrading gracefully at holes), evaluated
// with the hierarchy of Barill et al. 2018: a bounding-volume tree whose nodes far from p (beyond
// beta times their radius) count as one dipole. Ray parity stays the sign for closed meshes (it is
// exact there and faster); open meshes and soups use this. Far nodes are first-order (a dipole at
// the area-weighted centroid); an order-2 term alone, without the Hessian of the kernel, measured
// worse (a 29-degree cap: +20% against +6%), so accuracy comes from beta: at 3 the error stays
// under 0.02 (0.05 at 2) on a 39,600-triangle sphere, at 3 us per query. Debian has no library for it (libigl
// is not packaged), so it is written here, checked against the brute-force sum and CGAL.
#include <array>
#include <vector>

#include "maskctl/scene/mesh.hpp"

namespace maskctl::scene {

// The signed solid angle of triangle (a, b, c) seen from p, van Oosterom and Strackee; positive
// when p sees the triangle's back (p is on the side its normal points away from).
double solid_angle(const std::array<double, 3>& a, const std::array<double, 3>& b, const std::array<double, 3>& c,
                   const std::array<double, 3>& p);

class WindingNumber {
 public:
  // beta: far-field threshold in node radii (Barill's default is 2; larger is more exact).
  explicit WindingNumber(const TriangleMesh& mesh, double beta = 3.0);
  double operator()(const std::array<float, 3>& p) const;  // the fast hierarchical value
  double exact(const std::array<float, 3>& p) const;       // the brute-force sum, for tests
  // Inside when |w| > kInsideThreshold: the magnitude, so an open mesh oriented inward is still
  // inside. Not 0.5: a single open sheet (a wall, bumpy ground) has |w| -> 0.5 just beside it,
  // and the far-field approximation must not push it across; scans with holes read 0.7-1 inside.
  static constexpr double kInsideThreshold = 0.55;
  bool inside(const std::array<float, 3>& p) const;
  // A flat sheet encloses nothing: its area vectors all point one way (|sum| ~ total area).
  bool encloses_nothing() const { return flat_; }

 private:
  struct Node {
    std::array<double, 3> centre{};  // area-weighted centroid of its triangles
    std::array<double, 3> dipole{};  // sum of area vectors (area x unit normal)
    double radius = 0;               // from centre to its farthest vertex
    int first = 0, count = 0;        // triangles [first, first + count) of order_ (leaves)
    int left = -1, right = -1;
  };
  int build(int first, int count, int depth);
  std::vector<std::array<std::array<double, 3>, 3>> tris_;  // corners, in tree order
  std::vector<Node> nodes_;
  double beta_;
  bool flat_ = true;
};

}  // namespace maskctl::scene
