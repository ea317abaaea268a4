#pragma once
// The immutable runtime scene the goal layer queries: built once from a Scene (offline
// builder, as ozz-animation does for its runtime objects): SDF grid, floor and ceiling height
// maps, and the Embree scene for exact queries.
#include <memory>

#include "maskctl/scene/bake.hpp"
#include "maskctl/scene/embree_scene.hpp"
#include "maskctl/scene/winding_number.hpp"
#include "maskctl/scene/scene_file.hpp"
#include "maskctl/scene/signed_distance_grid.hpp"

namespace maskctl::scene {

struct BakedScene {
  Scene scene;
  SignedDistanceGrid sdf;
  // The SDF of the obstacles alone (walkable objects left out), what obstacle goals and the route
  // planner query: a foot on the floor is not a collision. The same as `sdf` without walkables.
  SignedDistanceGrid obstacle_sdf;
  HeightMap floor, ceiling;
  std::shared_ptr<const EmbreeScene> embree;
  double bake_seconds = 0;
  // Exact signed distance (Embree closest point; sign by ray parity over closed objects and by
  // the winding number over open ones, as the bake).
  float exact_signed_distance(const std::array<float, 3>& p) const;
  std::vector<std::shared_ptr<const EmbreeScene>> closed_objects;
  std::vector<std::shared_ptr<const WindingNumber>> open_objects;
};

// `full_sdf` false: only the obstacles' SDF is baked (what goals and the planner query), and
// `sdf` is left without values (its grid frame is kept); with walkables that halves the bake.
std::shared_ptr<const BakedScene> bake_scene(const Scene& scene, int threads = 0, bool full_sdf = true);

}  // namespace maskctl::scene
