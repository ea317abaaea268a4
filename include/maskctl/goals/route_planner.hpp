#pragma once
// Plan before optimising (METHOD.md 7.2): a collision-free, smooth pelvis route on the floor of a
// baked scene. Gradients of an SDF push a limb out of a wall but cannot turn a straight walk into a
// detour; the route does that, and joint-level optimisation then handles the limbs.
//
//   clearance map (xz grid: the smallest SDF over the body's height band, less the body radius;
//   low ceilings and obstacles at head height cost extra, the body can duck)
//   -> Dijkstra, 8-connected, cost = length x (1 + crowding + ducking) -> smoothing (Ceres:
//   curvature, fit and clearance terms) -> timed along its arc length -> per-frame pelvis xz.
// Plain data in and out, no libtorch.
#include <array>
#include <string>
#include <vector>

#include "maskctl/scene/baked_scene.hpp"

namespace maskctl::goals {

// How a route is timed along its arc length.
enum class RouteTiming {
  kEven,     // constant speed between stops: every leg takes all the frames up to its stop
  kOwnPace,  // the unconstrained motion's own pelvis speed, frame by frame: the last leg arrives
             // when that pace gets there and holds (a leg the pace cannot finish in time, and
             // every leg before a later stop, is the pace scaled to end on its stop's frame)
};

struct RouteOptions {
  RouteTiming timing = RouteTiming::kEven;
  double cell = 0.05;            // m, planning grid
  double body_radius = 0.22;     // m, the narrowest the body gets around the pelvis (shoulders + capsule)
  double comfort_radius = 0.45;  // m, clearance below this costs extra (keeps the route off walls)
  double crowding_cost = 2.0;    // extra cost per metre at zero comfort margin
  // Extra cost per metre where the head band is blocked: a metre ducked costs four walked (a
  // crouched gait is slower and harder), so the body walks round a short obstacle and ducks under
  // one across its way. At 30 it walked 2.4 m round the end of a 3 m beam it was asked to duck under.
  double duck_cost = 3.0;
  std::array<double, 2> hard_band{0.3, 0.95};  // m above the floor: legs and pelvis, must be clear
  std::array<double, 2> duck_band{1.05, 1.55}; // m above the floor: head and shoulders, may duck
  double padding = 1.0;          // m around the start, the stops and the scene
  int smoothing_iterations = 100;  // Ceres iterations (0: the grid path, resampled)
  std::string Validate() const;
};

// A stop the route must pass: the pelvis at (x, z) at a frame.
struct RouteStop {
  int frame = 0;
  std::array<double, 2> xz{0, 0};
};

// Where the pelvis may not go beyond the scene's geometry: axis-aligned xz boxes it must stay in.
struct RouteRegion {
  std::array<double, 2> min{-1e30, -1e30}, max{1e30, 1e30};
};

struct RoutePlan {
  bool found = false;
  std::string why;                              // when not found: one line saying where it failed
  std::vector<std::array<double, 2>> polyline;  // the smoothed route, start to last stop
  std::vector<std::array<double, 2>> pelvis;    // per frame xz, frames 0..frames-1
  double length = 0;                            // m
  double min_clearance = 0;                     // m, SDF over the hard band less nothing, along the route
  int ducking_cells = 0;                        // cells of the route under a head-height obstacle
  double seconds = 0;                           // planning time
  bool loop = false;                            // a loop in a region with no scene (goals/region_loop.hpp)
};

struct ClearanceMap {
  std::array<double, 2> origin{0, 0};  // xz of cell (0, 0)
  double cell = 0.05;
  std::array<int, 2> dims{0, 0};       // nx, nz; x fastest
  std::vector<float> hard;             // smallest SDF over the hard band, m
  std::vector<float> duck;             // smallest SDF over the duck band (and ceiling head room), m
  size_t index(int i, int k) const { return size_t(k) * size_t(dims[0]) + size_t(i); }
};

// The clearance map over the xz box [lo, hi].
ClearanceMap clearance_map(const scene::BakedScene& scene, std::array<double, 2> lo, std::array<double, 2> hi,
                           const RouteOptions& opt);

// Plans from `start` through `stops` (sorted by frame; the last one ends the route, later frames
// hold there) for a motion of `frames` frames. `pace`: the pelvis's horizontal distance from
// frame f - 1 to f (m, pace[0] unused) of the motion the prompt gives, for RouteTiming::kOwnPace;
// empty or shorter than `frames`, the missing frames count as standing still.
RoutePlan plan_route(const scene::BakedScene& scene, std::array<double, 2> start, const std::vector<RouteStop>& stops, int frames,
                     const std::vector<RouteRegion>& regions, const RouteOptions& opt = {}, const std::vector<double>& pace = {});

}  // namespace maskctl::goals
