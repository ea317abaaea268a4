#include "maskctl/goals/region_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace maskctl::goals {

namespace {

using Vec = std::array<double, 2>;

double cross(Vec a, Vec b) { return a[0] * b[1] - a[1] * b[0]; }
double norm(Vec a) { return std::hypot(a[0], a[1]); }

bool inside(const RouteRegion& r, Vec p, double margin) {
  return p[0] >= r.min[0] + margin && p[0] <= r.max[0] - margin && p[1] >= r.min[1] + margin && p[1] <= r.max[1] - margin;
}

// The steered point's path of `length` metres from `start` with heading `heading` round a
// circle (centre, radius) in the turning sense `sense` (+1: the sense in which cross(r, v) > 0).
struct SteeredPath {
  std::vector<Vec> points;        // every opt.step metres
  std::vector<double> curvature;  // 1/m, of the step that ends at each point (0 at the start)
};

SteeredPath steer_round(Vec start, Vec heading, Vec centre, double radius, int sense, double length, const RegionLoopOptions& opt) {
  SteeredPath path{{start}, {0.0}};
  Vec p = start, h = heading;
  const double max_turn = opt.step / (opt.turn_radius_ratio * radius);
  for (double s = 0; s < length; s += opt.step) {
    Vec r{p[0] - centre[0], p[1] - centre[1]};
    const double d = norm(r);
    Vec want = h;
    if (d > 1e-3 * radius) {
      Vec rh{r[0] / d, r[1] / d}, t{-sense * rh[1], sense * rh[0]};
      const double pull = opt.gain * (radius - d) / radius;  // > 0 inside the circle: outward
      want = {t[0] + pull * rh[0], t[1] + pull * rh[1]};
    }
    const double turn = std::clamp(std::atan2(cross(h, want), h[0] * want[0] + h[1] * want[1]), -max_turn, max_turn);
    const double c = std::cos(turn), sn = std::sin(turn);
    h = {c * h[0] - sn * h[1], sn * h[0] + c * h[1]};
    const double step = std::min(opt.step, length - s);
    p = {p[0] + step * h[0], p[1] + step * h[1]};
    path.points.push_back(p);
    path.curvature.push_back(std::abs(turn) / opt.step);
  }
  return path;
}

}  // namespace

RoutePlan plan_region_loop(const std::vector<Vec>& plain, const RouteRegion& region, const RegionLoopOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  RoutePlan plan;
  if (plain.size() < 2) return plan.why = "a route needs at least 2 frames", plan;
  if (!(opt.step > 0) || !(opt.turn_radius_ratio > 0) || !(opt.margin >= 0) || !(opt.lateral_acceleration > 0) || !(opt.fps > 0))
    return plan.why = "region loop: step, turn radius, margin, lateral acceleration and fps must be positive", plan;
  auto done = [&] {
    plan.found = true;
    plan.loop = true;
    plan.polyline = plan.pelvis;
    for (size_t f = 1; f < plan.pelvis.size(); ++f)
      plan.length += norm({plan.pelvis[f][0] - plan.pelvis[f - 1][0], plan.pelvis[f][1] - plan.pelvis[f - 1][1]});
    plan.min_clearance = std::numeric_limits<double>::infinity();
    for (const auto& p : plan.pelvis)
      plan.min_clearance = std::min({plan.min_clearance, p[0] - region.min[0], region.max[0] - p[0], p[1] - region.min[1], region.max[1] - p[1]});
    plan.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return plan;
  };
  if (std::all_of(plain.begin(), plain.end(), [&](Vec p) { return inside(region, p, opt.margin); })) {
    plan.pelvis = plain;
    return done();
  }
  const Vec start = plain[0];
  if (!inside(region, start, 0)) {
    std::ostringstream why;
    why << "no route: the motion starts at (" << start[0] << ", " << start[1] << "), outside the region it must stay in";
    return plan.why = why.str(), plan;
  }
  // The distance walked by each frame, the initial heading and the turning sense: the prompt's.
  std::vector<double> walked{0};
  for (size_t f = 1; f < plain.size(); ++f) walked.push_back(walked.back() + norm({plain[f][0] - plain[f - 1][0], plain[f][1] - plain[f - 1][1]}));
  Vec heading{0, 1};
  for (size_t f = 1; f < plain.size(); ++f) {
    Vec v{plain[f][0] - start[0], plain[f][1] - start[1]};
    if (norm(v) > 0.05) {
      heading = {v[0] / norm(v), v[1] / norm(v)};
      break;
    }
  }
  double turning = 0;
  for (size_t f = 2; f < plain.size(); ++f)
    turning += cross({plain[f - 1][0] - plain[f - 2][0], plain[f - 1][1] - plain[f - 2][1]}, {plain[f][0] - plain[f - 1][0], plain[f][1] - plain[f - 1][1]});
  const int sense = turning < 0 ? -1 : 1;
  const Vec centre{(region.min[0] + region.max[0]) / 2, (region.min[1] + region.max[1]) / 2};
  double radius = std::min(region.max[0] - region.min[0], region.max[1] - region.min[1]) / 2 - opt.margin;
  SteeredPath steered;
  for (; radius >= opt.min_radius; radius *= 0.95) {
    steered = steer_round(start, heading, centre, radius, sense, walked.back(), opt);
    if (std::all_of(steered.points.begin(), steered.points.end(), [&](Vec p) { return inside(region, p, opt.margin); })) break;
    steered.points.clear();
  }
  std::vector<Vec>& path = steered.points;
  if (path.empty()) {
    std::ostringstream why;
    why << "no route: no loop of radius >= " << opt.min_radius << " m fits the region with " << opt.margin << " m to spare";
    return plan.why = why.str(), plan;
  }
  if (path.size() < 2) path.push_back(path.back()), steered.curvature.push_back(0);
  // Timed as the unconstrained motion walks, slower where the bend ahead (the next frame's
  // worth of path at most) asks for it. The path is sampled every `step` metres.
  double along = 0;
  for (size_t f = 0; f < walked.size(); ++f) {
    if (f > 0) {
      const double want = walked[f] - walked[f - 1];
      const size_t i0 = std::min(size_t(along / opt.step), path.size() - 1), i1 = std::min(size_t((along + want) / opt.step) + 1, path.size());
      const double k = *std::max_element(steered.curvature.begin() + std::ptrdiff_t(i0), steered.curvature.begin() + std::ptrdiff_t(std::max(i1, i0 + 1)));
      const double cap = k > 0 ? std::sqrt(opt.lateral_acceleration / k) / opt.fps : want;
      along += std::min(want, cap);
    }
    const double at = along / opt.step;
    const size_t i = std::min(size_t(at), path.size() - 2);
    const double t = std::clamp(at - double(i), 0.0, 1.0);
    plan.pelvis.push_back({path[i][0] + t * (path[i + 1][0] - path[i][0]), path[i][1] + t * (path[i + 1][1] - path[i][1])});
  }
  return done();
}

}  // namespace maskctl::goals
