#include "maskctl/control/route_objective.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "maskctl/core/error.hpp"
#include "maskctl/goals/region_loop.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::control {

JointObjective route_objective(const std::vector<std::vector<std::array<double, 2>>>& routes, double band) {
  if (routes.empty() || routes[0].empty()) throw Error("route objective: no route");
  const int64_t B = int64_t(routes.size()), F = int64_t(routes[0].size());
  std::vector<float> xz;
  for (const auto& r : routes) {
    if (int64_t(r.size()) != F) throw Error("route objective: every route needs the same frames");
    for (const auto& p : r) xz.push_back(float(p[0])), xz.push_back(float(p[1]));
  }
  torch::Tensor target = torch::tensor(xz).view({B, F, 2});
  JointObjective o;
  o.name = "route";
  o.regulariser = true;
  o.evaluate = [target, band](const torch::Tensor& j) {
    const int64_t F = std::min(j.size(1), target.size(1));
    torch::Tensor pelvis = j.narrow(1, 0, F).select(2, smpl22::kPelvis).index({"...", torch::indexing::Slice(0, 3, 2)});
    torch::Tensor d = torch::sqrt(((pelvis - target.narrow(1, 0, F)).pow(2)).sum(-1) + 1e-12);  // [B, F]
    torch::Tensor v = torch::relu(d - band);
    ObjectiveValue r;
    // Squared, as joint control: the route is dense guidance, and the mean square tracks it well
    // (joint control on the pelvis reaches millimetres); the max keeps no frame behind.
    r.loss = 10 * (v * v).mean(1) + v.amax(1);
    torch::NoGradGuard ng;
    r.error = d.mean(1);
    r.worst = d.amax(1);
    r.met = v.amax(1) <= 0;
    return r;
  };
  return o;
}

JointTargets route_targets(const std::vector<std::vector<std::array<double, 2>>>& routes, const std::vector<JointPositions>& plain) {
  if (routes.empty() || routes.size() != plain.size()) throw Error("route targets: one unconstrained motion per route expected");
  const int64_t B = int64_t(routes.size()), F = int64_t(routes[0].size());
  JointTargets t{torch::zeros({B, F, 22, 3}), torch::zeros({B, F, 22}, torch::kBool)};
  auto pos = t.position.accessor<float, 4>();
  auto mask = t.mask.accessor<bool, 3>();
  for (int64_t b = 0; b < B; ++b) {
    if (int64_t(routes[size_t(b)].size()) != F || plain[size_t(b)].frames < 1) throw Error("route targets: every route needs the same frames");
    for (int64_t f = 0; f < F; ++f) {
      const int src = int(std::min<int64_t>(f, plain[size_t(b)].frames - 1));
      pos[b][f][smpl22::kPelvis][0] = float(routes[size_t(b)][size_t(f)][0]);
      pos[b][f][smpl22::kPelvis][1] = plain[size_t(b)].at(src, smpl22::kPelvis)[1];
      pos[b][f][smpl22::kPelvis][2] = float(routes[size_t(b)][size_t(f)][1]);
      mask[b][f][smpl22::kPelvis] = true;
    }
  }
  return t;
}

namespace {

bool holds_pelvis(const goals::Goal& g) { return std::find(g.joints.begin(), g.joints.end(), smpl22::kPelvis) != g.joints.end(); }

// A box the pelvis must stay in over every frame, or null.
const goals::Goal* pelvis_region_over_all_frames(const goals::GoalSpec& spec) {
  for (const auto& g : spec.goals)
    if (g.type == goals::GoalType::kRegionBox && holds_pelvis(g) && int(g.frames.size()) == spec.length) return &g;
  return nullptr;
}

// The pelvis's box for a region goal: every joint in the box keeps the pelvis about a body
// radius from its sides.
goals::RouteRegion pelvis_box(const goals::Goal& g, double body_radius) {
  const double inset = g.joints.size() > 1 ? body_radius : 0.0;
  return {{g.box_min[0] + inset, g.box_min[2] + inset}, {g.box_max[0] - inset, g.box_max[2] - inset}};
}

}  // namespace

bool needs_route(const goals::GoalSpec& spec) {
  bool scene_goal = false, waypoint = false;
  for (const auto& g : spec.goals) {
    if (g.type == goals::GoalType::kTrajectory && holds_pelvis(g)) return false;
    scene_goal = scene_goal || g.type == goals::GoalType::kObstacle || g.type == goals::GoalType::kUnderCeiling;
    waypoint = waypoint || (g.type == goals::GoalType::kWaypoint && holds_pelvis(g));
  }
  if (!spec.scene.empty()) return scene_goal;
  // No scene: a box for the whole motion takes a loop inside it (goals/region_loop.hpp), unless
  // pelvis waypoints say where to go (they are joint control already).
  return !waypoint && pelvis_region_over_all_frames(spec) != nullptr;
}

goals::RoutePlan plan_for_goals(const goals::CompiledGoals& compiled, const JointPositions& plain, const goals::RouteOptions& opt) {
  const auto& spec = compiled.spec();
  if (plain.frames < 2 || plain.joints != smpl22::kJoints) throw Error("route planning: a motion of [T >= 2, 22, 3] expected");
  const int T = std::min(plain.frames, spec.length);
  if (!compiled.scene()) {
    const goals::Goal* region = pelvis_region_over_all_frames(spec);
    if (!region) throw Error({spec.file.string()}, "a route needs the spec's scene or a region for the whole motion");
    std::vector<std::array<double, 2>> pelvis;
    // One point per frame of the controlled motion (spec.length); past the end of `plain` it holds.
    for (int f = 0; f < spec.length; ++f) {
      const float* q = plain.at(std::min(f, T - 1), smpl22::kPelvis);
      pelvis.push_back({q[0], q[2]});
    }
    return goals::plan_region_loop(pelvis, pelvis_box(*region, opt.body_radius));
  }
  std::vector<goals::RouteStop> stops;
  std::vector<std::pair<bool, goals::RouteRegion>> windowed;  // (over every frame, region)
  for (const auto& g : spec.goals) {
    if (g.type == goals::GoalType::kWaypoint && holds_pelvis(g) && g.axes[0] && g.axes[2])
      stops.push_back({g.frames[0], {g.targets[0][0], g.targets[0][2]}});
    if (g.type == goals::GoalType::kRegionBox && holds_pelvis(g))
      windowed.push_back({int(g.frames.size()) == spec.length, pelvis_box(g, opt.body_radius)});
  }
  std::sort(stops.begin(), stops.end(), [](const auto& a, const auto& b) { return a.frame < b.frame; });
  if (stops.empty()) {
    const float* end = plain.at(T - 1, smpl22::kPelvis);
    stops.push_back({T - 1, {end[0], end[2]}});
  }
  const float* s = plain.at(0, smpl22::kPelvis);
  // A region over only some frames (a corridor to pass through) bounds the whole route when the
  // start and every stop lie in it: the route can then stay inside, and a detour round the
  // corridor's walls would leave it in those frames.
  auto inside = [](const goals::RouteRegion& r, double x, double z) { return x >= r.min[0] && x <= r.max[0] && z >= r.min[1] && z <= r.max[1]; };
  std::vector<goals::RouteRegion> regions;
  for (const auto& [all_frames, r] : windowed) {
    bool contains = inside(r, s[0], s[2]);
    for (const auto& st : stops) contains = contains && inside(r, st.xz[0], st.xz[1]);
    if (all_frames || contains) regions.push_back(r);
  }
  if (opt.timing != goals::RouteTiming::kOwnPace) return goals::plan_route(*compiled.scene(), {s[0], s[2]}, stops, spec.length, regions, opt);
  // The pace is that of the pelvis averaged over half a second, so a step's sway does not count as
  // distance walked.
  auto smoothed = [&](int f) {
    std::array<double, 2> m{0, 0};
    const int lo = std::max(0, f - 5), hi = std::min(T - 1, f + 5);
    for (int k = lo; k <= hi; ++k) m[0] += plain.at(k, smpl22::kPelvis)[0], m[1] += plain.at(k, smpl22::kPelvis)[2];
    return std::array<double, 2>{m[0] / (hi - lo + 1), m[1] / (hi - lo + 1)};
  };
  std::vector<double> pace(size_t(spec.length), 0.0);
  for (int f = 1; f < T; ++f) {
    const auto a = smoothed(f - 1), b = smoothed(f);
    pace[size_t(f)] = std::hypot(b[0] - a[0], b[1] - a[1]);
  }
  return goals::plan_route(*compiled.scene(), {s[0], s[2]}, stops, spec.length, regions, opt, pace);
}

nlohmann::json route_json(const goals::RoutePlan& plan) {
  nlohmann::json j{{"found", plan.found}};
  if (!plan.found) return j["why"] = plan.why, j;
  nlohmann::json per_frame = nlohmann::json::array();
  for (const auto& p : plan.pelvis) per_frame.push_back({p[0], p[1]});
  j["length_m"] = plan.length;
  j["min_clearance_m"] = plan.min_clearance;
  j["ducking_cells"] = plan.ducking_cells;
  j["seconds"] = plan.seconds;
  j["kind"] = plan.loop ? "loop in region" : "scene";
  j["pelvis_xz"] = per_frame;
  return j;
}

}  // namespace maskctl::control
