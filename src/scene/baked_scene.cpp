#include "maskctl/scene/baked_scene.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

namespace maskctl::scene {

float BakedScene::exact_signed_distance(const std::array<float, 3>& p) const {
  float d = embree->closest(p).distance;
  if (scene.bake.sign == SignMethod::kNone) return d;
  for (const auto& o : closed_objects)
    if (o->inside_parity(p)) return -d;
  for (const auto& o : open_objects)
    if (o->inside(p)) return -d;
  return d;
}

std::shared_ptr<const BakedScene> bake_scene(const Scene& s, int threads, bool full_sdf) {
  auto t0 = std::chrono::steady_clock::now();
  auto b = std::make_shared<BakedScene>();
  b->scene = s;
  BakeOptions o = s.bake;
  o.threads = threads;
  // Objects must point at b->scene's meshes, which outlive the bake.
  const bool walkables = b->scene.has_walkable();
  b->sdf = full_sdf || !walkables ? bake_sdf(b->scene.sdf_objects(), o) : sdf_grid_frame(b->scene.sdf_objects(), o);
  if (!walkables) {
    b->obstacle_sdf = b->sdf;
  } else if (auto obstacles = b->scene.obstacle_objects(); !obstacles.empty()) {
    b->obstacle_sdf = bake_sdf(obstacles, o);
  } else {
    // Nothing but floor: no obstacle anywhere (far, on the floor's grid).
    b->obstacle_sdf = b->sdf;
    b->obstacle_sdf.values.assign(size_t(b->sdf.dims[0]) * size_t(b->sdf.dims[1]) * size_t(b->sdf.dims[2]), 1e3f);
  }
  TriangleMesh all = b->scene.combined();
  b->embree = std::make_shared<EmbreeScene>(all);
  const bool all_winding = s.bake.sign == SignMethod::kWindingNumber;
  for (const auto& obj : b->scene.objects)
    for (const auto& part : connected_components(obj.mesh)) {
      if ((obj.report.closed || is_watertight(part)) && !all_winding) b->closed_objects.push_back(std::make_shared<EmbreeScene>(part));
      else b->open_objects.push_back(std::make_shared<WindingNumber>(part));
    }
  Box3 box = b->sdf.box();
  b->floor = bake_floor(*b->embree, box, s.height_cell, s.floor_probe, s.floor_height, threads);
  b->ceiling = bake_ceiling(*b->embree, box, s.height_cell, s.ceiling_probe, 1e4f, threads);  // "no ceiling" = very high, finite for gradients
  b->bake_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return b;
}

}  // namespace maskctl::scene
