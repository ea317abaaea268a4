#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/goals/objectives.hpp"
#include "maskctl/render/motion_picture.hpp"
#include "maskctl/render/pose_strip.hpp"

namespace maskctl::cli {

namespace {

// The planned route in a motion's JSON (what `generate --goals` writes beside the npy), if any.
std::vector<std::array<double, 2>> route_from_json(const std::filesystem::path& json, int frames) {
  std::vector<std::array<double, 2>> route;
  if (!std::filesystem::exists(json)) return route;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(json));
  } catch (const nlohmann::json::exception& e) {
    throw Error({json.string()}, std::string("not valid JSON: ") + e.what());
  }
  const auto* r = j.contains("control") && j["control"].contains("route") ? &j["control"]["route"] : nullptr;
  if (!r || !r->contains("pelvis_xz")) return route;
  for (const auto& p : (*r)["pelvis_xz"]) {
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      throw Error({json.string(), 0, 0, "control.route.pelvis_xz"}, "[x, z] pairs expected");
    route.push_back({p[0].get<double>(), p[1].get<double>()});
  }
  if (int(route.size()) != frames) route.clear();  // a route for another motion: not drawn
  return route;
}

}  // namespace

void add_render(CLI::App& app, Globals& g) {
  struct Opts {
    std::string motion, goals, out, json, title;
    int width = 0, height = 700;
    int poses = 0;
    std::vector<int> frames;
    std::string views = "both";
    double stretch = render::PoseStrip{}.stretch_tolerance;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("render", "picture of a motion (PNG): top view with the scene, paths, route, regions, waypoints, "
                                         "violations in red; side view with head height, targets and ceilings");
  c->add_option("--motion", o->motion, "joints .npy [T,22,3], or a .bvh (retargeted by the map its joint names pick, as convert does)")->required();
  c->add_option("--goals", o->goals, "goal spec YAML (its scene, regions, waypoints and targets are drawn)");
  c->add_option("--route-json", o->json, "the motion's JSON with a planned route (default: the .json beside the .npy, if any)");
  c->add_option("--out", o->out, "PNG to write")->required();
  c->add_option("--title", o->title, "title (default: the motion's file name)");
  // Given or not, not a magic value: 0 and -5 were taken as "the default".
  auto* width = c->add_option("--width", o->width, "pixels (default 1400, or 1600 for a pose strip)");
  c->add_option("--height", o->height, "pixels")->capture_default_str();
  c->add_option("--poses", o->poses, "draw a strip of this many stick figures at evenly spaced frames instead (bones off their median "
                                      "length in red; a person judges bodies on it)")
      ->check(CLI::Range(1, 64));
  c->add_option("--frames", o->frames, "the strip's frames instead of evenly spaced ones, comma-separated")->delimiter(',');
  c->add_option("--views", o->views, "the strip's rows: side, front or both")
      ->check(CLI::IsMember({"side", "front", "both"}))
      ->capture_default_str();
  c->add_option("--stretch", o->stretch, "the strip draws bones more than this fraction off their median length in red")
      ->check(positive_finite())
      ->capture_default_str();
  c->callback([o, &g, width] {
    JointPositions m = read_motion_input(o->motion);
    const std::string title = o->title.empty() ? std::filesystem::path(o->motion).filename().string() : o->title;
    if (o->poses > 0 || !o->frames.empty()) {
      render::PoseStrip s;
      if (o->views != "front") s.rows.push_back({&m, "motion", render::PoseView::kSide});
      if (o->views != "side") s.rows.push_back({&m, "motion", render::PoseView::kFront});
      s.frames = o->frames;
      if (o->poses > 0) s.poses = o->poses;
      s.stretch_tolerance = o->stretch;
      s.title = title;
      if (width->count() > 0) s.width = o->width;
      const auto r = render::render_pose_strip(s, o->out);
      if (!g.quiet)
        std::cout << o->out << ": " << r.frames.front().size() << " poses of " << m.frames << " frames, " << r.stretched_bones
                  << " bones drawn more than " << o->stretch * 100 << "% off their median length (largest " << r.max_change * 100 << "%)\n";
      return;
    }
    std::unique_ptr<goals::CompiledGoals> compiled;
    if (!o->goals.empty()) compiled = std::make_unique<goals::CompiledGoals>(goals::compile_goals(o->goals, m.frames, g.threads));
    render::MotionPicture p;
    p.motion = &m;
    p.spec = compiled ? &compiled->spec() : nullptr;
    p.scene = compiled ? compiled->scene() : nullptr;
    std::filesystem::path json = o->json.empty() ? std::filesystem::path(o->motion).replace_extension(".json") : std::filesystem::path(o->json);
    p.route = route_from_json(json, m.frames);
    p.title = title;
    if (width->count() > 0) p.width = o->width;
    p.height = o->height;
    const int bad = render::render_motion_picture(p, o->out);
    if (!g.quiet)
      std::cout << o->out << ": " << m.frames << " frames" << (p.route.empty() ? "" : ", planned route") << ", " << bad
                << " joint-frames in an obstacle or outside a region\n";
  });
}

}  // namespace maskctl::cli
