#include "maskctl/goals/route_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>

#include "maskctl/goals/route_smoothing.hpp"

namespace maskctl::goals {

std::string RouteOptions::Validate() const {
  if (!(cell >= 0.01 && cell <= 1)) return "route cell must be 0.01..1 m";
  if (!(body_radius > 0 && comfort_radius >= body_radius)) return "route radii: 0 < body radius <= comfort radius expected";
  if (!(crowding_cost >= 0 && duck_cost >= 0)) return "route costs must be >= 0";
  if (!(hard_band[0] < hard_band[1] && duck_band[0] < duck_band[1])) return "route height bands must be increasing";
  if (!(padding >= 0) || smoothing_iterations < 0) return "route padding and smoothing iterations must be >= 0";
  return "";
}

namespace {

float sdf_at(const scene::SignedDistanceGrid& g, double x, double y, double z) {
  const float p[3] = {float(x), float(y), float(z)};
  float v = 0;
  g.lookup(p, &v, nullptr);
  return v;
}

// Sample heights spread over a band, at most 15 cm apart.
std::vector<double> band_heights(std::array<double, 2> band) {
  const int n = std::max(2, int(std::ceil((band[1] - band[0]) / 0.15)) + 1);
  std::vector<double> h;
  h.reserve(size_t(n));
  for (int i = 0; i < n; ++i) h.push_back(band[0] + (band[1] - band[0]) * i / (n - 1));
  return h;
}

struct Grid {
  const ClearanceMap& map;
  const RouteOptions& opt;
  const std::vector<RouteRegion>& regions;
  std::array<int, 2> cell_of(std::array<double, 2> p) const {
    return {int(std::lround((p[0] - map.origin[0]) / map.cell)), int(std::lround((p[1] - map.origin[1]) / map.cell))};
  }
  std::array<double, 2> centre(int i, int k) const { return {map.origin[0] + i * map.cell, map.origin[1] + k * map.cell}; }
  bool inside(int i, int k) const { return i >= 0 && k >= 0 && i < map.dims[0] && k < map.dims[1]; }
  bool free(int i, int k) const {
    if (!inside(i, k) || map.hard[map.index(i, k)] < opt.body_radius) return false;
    const auto c = centre(i, k);
    for (const auto& r : regions)
      if (c[0] < r.min[0] || c[0] > r.max[0] || c[1] < r.min[1] || c[1] > r.max[1]) return false;
    return true;
  }
  bool ducks(int i, int k) const { return map.duck[map.index(i, k)] < opt.body_radius * 0.6; }
  double cost(int i, int k) const {
    const double c = map.hard[map.index(i, k)];
    return 1 + opt.crowding_cost * std::max(0.0, opt.comfort_radius - c) / opt.comfort_radius + (ducks(i, k) ? opt.duck_cost : 0.0);
  }
};

// The nearest free cell within `reach` cells (itself when free), or {-1, -1}.
std::array<int, 2> nearest_free(const Grid& g, std::array<int, 2> c, int reach) {
  if (g.free(c[0], c[1])) return c;
  for (int r = 1; r <= reach; ++r)
    for (int di = -r; di <= r; ++di)
      for (int dk = -r; dk <= r; ++dk)
        if ((std::abs(di) == r || std::abs(dk) == r) && g.free(c[0] + di, c[1] + dk)) return {c[0] + di, c[1] + dk};
  return {-1, -1};
}

// Dijkstra on the 8-connected grid; empty when `to` cannot be reached.
std::vector<std::array<int, 2>> grid_path(const Grid& g, std::array<int, 2> from, std::array<int, 2> to) {
  const int nx = g.map.dims[0], nz = g.map.dims[1];
  std::vector<double> dist(size_t(nx) * size_t(nz), std::numeric_limits<double>::infinity());
  std::vector<int> prev(dist.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  const int src = from[1] * nx + from[0], dst = to[1] * nx + to[0];
  dist[size_t(src)] = 0;
  q.push({0, src});
  static const int di[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dk[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!q.empty()) {
    auto [d, u] = q.top();
    q.pop();
    if (u == dst) break;
    if (d > dist[size_t(u)]) continue;
    const int ui = u % nx, uk = u / nx;
    for (int n = 0; n < 8; ++n) {
      const int vi = ui + di[n], vk = uk + dk[n];
      if (!g.free(vi, vk)) continue;
      const double step = (n < 4 ? 1.0 : std::sqrt(2.0)) * g.map.cell * 0.5 * (g.cost(ui, uk) + g.cost(vi, vk));
      const int v = vk * nx + vi;
      if (d + step < dist[size_t(v)]) dist[size_t(v)] = d + step, prev[size_t(v)] = u, q.push({d + step, v});
    }
  }
  std::vector<std::array<int, 2>> path;
  if (!std::isfinite(dist[size_t(dst)])) return path;
  for (int u = dst; u != -1; u = prev[size_t(u)]) path.push_back({u % nx, u / nx});
  std::reverse(path.begin(), path.end());
  return path;
}

double seg_len(const std::array<double, 2>& a, const std::array<double, 2>& b) { return std::hypot(b[0] - a[0], b[1] - a[1]); }

// Points every `spacing` metres along a polyline (its ends kept).
std::vector<std::array<double, 2>> resample(const std::vector<std::array<double, 2>>& p, double spacing) {
  double total = 0;
  for (size_t i = 1; i < p.size(); ++i) total += seg_len(p[i - 1], p[i]);
  const int n = std::max(1, int(std::ceil(total / spacing)));
  std::vector<std::array<double, 2>> out;
  size_t seg = 1;
  double acc = 0;
  for (int s = 0; s <= n; ++s) {
    const double want = total * s / n;
    while (seg + 1 < p.size() && acc + seg_len(p[seg - 1], p[seg]) < want) acc += seg_len(p[seg - 1], p[seg]), ++seg;
    if (p.size() == 1) {
      out.push_back(p[0]);
      continue;
    }
    const double l = seg_len(p[seg - 1], p[seg]), t = l > 0 ? std::clamp((want - acc) / l, 0.0, 1.0) : 0.0;
    out.push_back({p[seg - 1][0] + t * (p[seg][0] - p[seg - 1][0]), p[seg - 1][1] + t * (p[seg][1] - p[seg - 1][1])});
  }
  return out;
}

// Distance along a leg of length `total` at frames frame0..frame1 (0 at frame0).
std::vector<double> leg_timing(RouteTiming timing, const std::vector<double>& pace, int frame0, int frame1, double total, bool last_leg) {
  const size_t n = size_t(frame1 - frame0 + 1);
  if (n == 1) return {total};
  std::vector<double> cum(n, 0.0);
  double walked = 0;
  if (timing == RouteTiming::kOwnPace)
    for (size_t i = 1; i < n; ++i) {
      const size_t f = size_t(frame0) + i;
      cum[i] = walked += f < pace.size() ? std::max(0.0, pace[f]) : 0.0;
    }
  // A prompt that stands still gives no pace to scale: even timing is all that is left.
  if (timing == RouteTiming::kEven || walked < 1e-6) {
    for (size_t i = 0; i < n; ++i) cum[i] = total * double(i) / double(n - 1);
    return cum;
  }
  // The last leg arrives early and holds; any other leg must reach its stop on the stop's frame.
  const double scale = last_leg && walked >= total ? 1.0 : total / walked;
  for (auto& c : cum) c = std::min(total, c * scale);
  return cum;
}

}  // namespace

ClearanceMap clearance_map(const scene::BakedScene& scene, std::array<double, 2> lo, std::array<double, 2> hi, const RouteOptions& opt) {
  ClearanceMap m;
  m.cell = opt.cell;
  m.origin = lo;
  m.dims = {int(std::ceil((hi[0] - lo[0]) / opt.cell)) + 1, int(std::ceil((hi[1] - lo[1]) / opt.cell)) + 1};
  m.hard.assign(size_t(m.dims[0]) * size_t(m.dims[1]), 0.f);
  m.duck = m.hard;
  const auto hard = band_heights(opt.hard_band), duck = band_heights(opt.duck_band);
  for (int k = 0; k < m.dims[1]; ++k)
    for (int i = 0; i < m.dims[0]; ++i) {
      const double x = lo[0] + i * opt.cell, z = lo[1] + k * opt.cell;
      const double floor = scene.floor.values.empty() ? 0.0 : scene.floor.lookup(float(x), float(z), nullptr, nullptr);
      float h = std::numeric_limits<float>::infinity(), d = h;
      for (double y : hard) h = std::min(h, sdf_at(scene.obstacle_sdf, x, floor + y, z));
      for (double y : duck) d = std::min(d, sdf_at(scene.obstacle_sdf, x, floor + y, z));
      if (!scene.ceiling.values.empty()) {
        const double ceiling = scene.ceiling.lookup(float(x), float(z), nullptr, nullptr);
        d = std::min(d, float(ceiling - floor - opt.duck_band[1]));
      }
      m.hard[m.index(i, k)] = h;
      m.duck[m.index(i, k)] = d;
    }
  return m;
}

RoutePlan plan_route(const scene::BakedScene& scene, std::array<double, 2> start, const std::vector<RouteStop>& stops, int frames,
                     const std::vector<RouteRegion>& regions, const RouteOptions& opt, const std::vector<double>& pace) {
  auto t0 = std::chrono::steady_clock::now();
  RoutePlan plan;
  if (auto why = opt.Validate(); !why.empty()) return plan.why = why, plan;
  if (stops.empty() || frames < 2) return plan.why = "a route needs a stop and at least 2 frames", plan;
  std::array<double, 2> lo{start[0], start[1]}, hi = lo;
  for (const auto& s : stops)
    for (int a = 0; a < 2; ++a) lo[size_t(a)] = std::min(lo[size_t(a)], s.xz[size_t(a)]), hi[size_t(a)] = std::max(hi[size_t(a)], s.xz[size_t(a)]);
  const auto box = scene.obstacle_sdf.box();
  if (!box.empty()) {
    lo = {std::min(lo[0], double(box.min[0])), std::min(lo[1], double(box.min[2]))};
    hi = {std::max(hi[0], double(box.max[0])), std::max(hi[1], double(box.max[2]))};
  }
  lo = {lo[0] - opt.padding, lo[1] - opt.padding};
  hi = {hi[0] + opt.padding, hi[1] + opt.padding};
  const ClearanceMap map = clearance_map(scene, lo, hi, opt);
  const Grid g{map, opt, regions};
  const int reach = int(std::ceil(0.5 / opt.cell));
  std::vector<std::array<double, 2>> raw{start};
  std::vector<size_t> stop_index;  // index in `raw` of each stop
  std::array<int, 2> from = nearest_free(g, g.cell_of(start), reach);
  if (from[0] < 0) return plan.why = "no route: the start is not within 0.5 m of free space", plan;
  for (size_t s = 0; s < stops.size(); ++s) {
    std::array<int, 2> to = nearest_free(g, g.cell_of(stops[s].xz), reach);
    std::ostringstream at;
    at << "(" << stops[s].xz[0] << ", " << stops[s].xz[1] << ") at frame " << stops[s].frame;
    if (to[0] < 0) return plan.why = "no route: stop " + at.str() + " is not within 0.5 m of free space for a body of radius " + std::to_string(opt.body_radius) + " m", plan;
    auto path = grid_path(g, from, to);
    if (path.empty()) return plan.why = "no route to stop " + at.str() + ": the free space for a body of radius " + std::to_string(opt.body_radius) + " m does not connect to it", plan;
    for (size_t i = 1; i < path.size(); ++i) raw.push_back(g.centre(path[i][0], path[i][1]));
    raw.push_back(stops[s].xz);
    stop_index.push_back(raw.size() - 1);
    from = to;
  }
  // Smooth each leg between stops (stops stay where the goals put them), then time it.
  std::vector<std::array<double, 2>> route;
  plan.pelvis.assign(size_t(frames), start);
  size_t begin = 0;
  int frame0 = 0;
  SmoothingWeights w;
  w.min_clearance = opt.body_radius + 0.08;
  for (size_t s = 0; s < stops.size(); ++s) {
    std::vector<std::array<double, 2>> leg(raw.begin() + std::ptrdiff_t(begin), raw.begin() + std::ptrdiff_t(stop_index[s]) + 1);
    leg = smooth_route(resample(leg, 0.1), map, w, opt.smoothing_iterations);
    const int frame1 = std::clamp(stops[s].frame, frame0, frames - 1);
    double total = 0;
    std::vector<double> cum{0};
    for (size_t i = 1; i < leg.size(); ++i) cum.push_back(total += seg_len(leg[i - 1], leg[i]));
    const std::vector<double> along = leg_timing(opt.timing, pace, frame0, frame1, total, s + 1 == stops.size());
    for (int f = frame0; f <= frame1; ++f) {
      const double want = along[size_t(f - frame0)];
      size_t i = size_t(std::upper_bound(cum.begin(), cum.end(), want) - cum.begin());
      i = std::clamp<size_t>(i, 1, leg.size() - 1);
      const double l = cum[i] - cum[i - 1], t = l > 0 ? std::clamp((want - cum[i - 1]) / l, 0.0, 1.0) : 0.0;
      plan.pelvis[size_t(f)] = leg.size() == 1 ? leg[0]
                                               : std::array<double, 2>{leg[i - 1][0] + t * (leg[i][0] - leg[i - 1][0]),
                                                                       leg[i - 1][1] + t * (leg[i][1] - leg[i - 1][1])};
    }
    route.insert(route.end(), leg.begin() + (route.empty() ? 0 : 1), leg.end());
    plan.length += total;
    begin = stop_index[s];
    frame0 = frame1;
  }
  for (int f = frame0 + 1; f < frames; ++f) plan.pelvis[size_t(f)] = plan.pelvis[size_t(frame0)];
  plan.polyline = route;
  plan.min_clearance = std::numeric_limits<double>::infinity();
  for (const auto& p : route) {
    const auto c = g.cell_of(p);
    if (!g.inside(c[0], c[1])) continue;
    plan.min_clearance = std::min(plan.min_clearance, double(map.hard[map.index(c[0], c[1])]));
    plan.ducking_cells += g.ducks(c[0], c[1]) ? 1 : 0;
  }
  plan.found = true;
  plan.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return plan;
}

}  // namespace maskctl::goals
