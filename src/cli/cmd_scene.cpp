#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "maskctl/core/json_text.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/goals/scene_fields.hpp"
#include "maskctl/scene/baked_scene.hpp"

namespace maskctl::cli {

void add_scene(CLI::App& app, Globals& g) {
  auto* s = app.add_subcommand("scene", "scene tools: check meshes, bake, query signed distances");
  s->require_subcommand(1);
  // Like generate's --scene: a scene YAML, or one bare mesh in given units and up axis.
  struct SceneArg {
    std::string path, units = "m", up_axis = "y";
    scene::Scene read() const { return scene::read_scene_or_mesh(path, units, up_axis); }
  };
  auto add_scene_arg = [](CLI::App* c, SceneArg& a) {
    c->add_option("--scene", a.path, "scene YAML or a bare mesh (.obj/.ply/.off/.stl; a floor is added under it)")->required();
    c->add_option("--units", a.units, "units of a bare --scene mesh: m, cm, mm or in")->capture_default_str();
    c->add_option("--up-axis", a.up_axis, "up axis of a bare --scene mesh: y or z")->capture_default_str();
  };
  auto checked = std::make_shared<SceneArg>();
  auto json = std::make_shared<bool>(false);
  auto* c = s->add_subcommand("check", "load a scene, validate and repair its meshes, bake it, print the report");
  add_scene_arg(c, *checked);
  c->add_flag("--json", *json, "JSON output");
  c->callback([checked, json, &g] {
    auto sc = checked->read();
    auto baked = scene::bake_scene(sc, g.threads);
    nlohmann::json j = {{"scene", checked->path}, {"bake_seconds", baked->bake_seconds},
                        {"grid", {{"dims", baked->sdf.dims}, {"voxel", baked->sdf.voxel}, {"origin", baked->sdf.origin}}}};
    size_t tris = 0;
    for (const auto& o : baked->scene.objects) {
      tris += o.mesh.triangles();
      j["objects"].push_back({{"name", o.name}, {"source", o.source}, {"triangles", o.mesh.triangles()}, {"closed", o.report.closed},
                              {"self_intersects", o.report.self_intersects}, {"repairs", o.report.repairs}});
    }
    j["triangles"] = tris;
    if (*json) {
      std::cout << json_text(j) << "\n";
      return;
    }
    std::cout << checked->path << ": " << baked->scene.objects.size() << " objects, " << tris << " triangles\n";
    for (const auto& o : baked->scene.objects) {
      std::cout << "  " << o.name << " (" << o.source << "): " << o.mesh.triangles() << " triangles, " << (o.report.closed ? "closed" : "open")
                << (o.report.self_intersects ? ", self-intersecting" : "");
      for (const auto& r : o.report.repairs) std::cout << "; repaired: " << r;
      std::cout << "\n";
    }
    std::cout << "  SDF grid " << baked->sdf.dims[0] << "x" << baked->sdf.dims[1] << "x" << baked->sdf.dims[2] << " at " << baked->sdf.voxel
              << " m, baked in " << baked->bake_seconds << " s\n";
  });
  struct SdfOpts {
    SceneArg scene;
    std::string points, out;
    bool exact = false;
  };
  auto o = std::make_shared<SdfOpts>();
  auto* d = s->add_subcommand("sdf", "signed distances at points [N,3] (.npy) from the baked grid, or exact with --exact");
  add_scene_arg(d, o->scene);
  d->add_option("--points", o->points, "points .npy [N,3]")->required();
  d->add_option("--out", o->out, "distances .npy [N]")->required();
  d->add_flag("--exact", o->exact, "exact Embree closest-point queries instead of the grid");
  d->callback([o, &g] {
    NpyArray p = read_npy(o->points);
    if (p.shape.size() != 2 || p.shape[1] != 3) throw Error({o->points}, "points [N,3] expected");
    for (size_t i = 0; i < p.data.size(); ++i)
      if (!std::isfinite(p.data[i])) throw Error({o->points}, "point " + std::to_string(i / 3) + " has a non-finite coordinate");
    auto baked = scene::bake_scene(o->scene.read(), g.threads);
    std::vector<float> out(size_t(p.shape[0]));
    int64_t outside = 0;
    if (o->exact) {
      for (size_t i = 0; i < out.size(); ++i) out[i] = baked->exact_signed_distance({p.data[3 * i], p.data[3 * i + 1], p.data[3 * i + 2]});
    } else {
      torch::Tensor t = torch::from_blob(p.data.data(), {p.shape[0], 3}, torch::kFloat32);
      torch::Tensor v = goals::sdf_lookup(baked->sdf, t, &outside).contiguous();
      std::memcpy(out.data(), v.data_ptr<float>(), out.size() * 4);
    }
    write_npy(o->out, {int64_t(out.size())}, out.data());
    if (!g.quiet)
      std::cout << "wrote " << out.size() << " distances to " << o->out << (o->exact ? " (exact)" : "")
                << (outside ? ", " + std::to_string(outside) + " points outside the grid (continuous extension)" : "") << "\n";
  });
}

}  // namespace maskctl::cli
