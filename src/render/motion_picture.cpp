#include "maskctl/render/motion_picture.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::render {

std::string MotionPicture::Validate() const {
  if (!motion || motion->frames < 1 || motion->joints != smpl22::kJoints) return "a motion of [T, 22, 3] is required";
  if (width < 200 || height < 150 || width > 8000 || height > 8000) return "picture size must be 200..8000 x 150..8000 pixels";
  if (!route.empty() && int(route.size()) != motion->frames) return "the route needs one point per frame of the motion";
  return "";
}

namespace {

constexpr Rgba kInk{0.15, 0.15, 0.15, 1}, kGrid{0.85, 0.85, 0.85, 1}, kFoot{0.15, 0.60, 0.30, 0.8}, kTarget{0.95, 0.55, 0.05, 1},
    kRegion{0.10, 0.60, 0.60, 1}, kCeiling{0.80, 0.20, 0.20, 1};

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

float obstacle_sdf(const scene::BakedScene& s, double x, double y, double z) {
  const float p[3] = {float(x), float(y), float(z)};
  float v = 0;
  s.obstacle_sdf.lookup(p, &v, nullptr);
  return v;
}

bool in_box(const goals::Goal& g, const float* p) {
  for (int a = 0; a < 3; ++a)
    if (p[a] < g.box_min[size_t(a)] || p[a] > g.box_max[size_t(a)]) return false;
  return true;
}

}  // namespace

TopView top_view(const MotionPicture& p) {
  double lo[2] = {1e30, 1e30}, hi[2] = {-1e30, -1e30};
  auto grow = [&](double x, double z) {
    lo[0] = std::min(lo[0], x), lo[1] = std::min(lo[1], z), hi[0] = std::max(hi[0], x), hi[1] = std::max(hi[1], z);
  };
  for (int t = 0; t < p.motion->frames; ++t)
    for (int k = 0; k < p.motion->joints; ++k) grow(p.motion->at(t, k)[0], p.motion->at(t, k)[2]);
  for (const auto& r : p.route) grow(r[0], r[1]);
  if (p.spec)
    for (const auto& g : p.spec->goals)
      for (const auto& t : g.targets) grow(t[0], t[2]);
  // The scene, but no further than 2 m beyond the motion (a floor can be huge).
  if (p.scene && !p.scene->obstacle_sdf.box().empty()) {
    const auto b = p.scene->obstacle_sdf.box();
    const double l0 = lo[0] - 2, l1 = lo[1] - 2, h0 = hi[0] + 2, h1 = hi[1] + 2;
    grow(std::clamp(double(b.min[0]), l0, h0), std::clamp(double(b.min[2]), l1, h1));
    grow(std::clamp(double(b.max[0]), l0, h0), std::clamp(double(b.max[2]), l1, h1));
  }
  TopView v;
  const double side = double(std::min(p.height, p.width / 2)) - 2 * v.margin;
  const double span = std::max({hi[0] - lo[0], hi[1] - lo[1], 1.0}) + 0.4;
  v.scale = side / span;
  v.x0 = (lo[0] + hi[0]) / 2 - span / 2;
  v.z0 = (lo[1] + hi[1]) / 2 - span / 2;
  v.bottom = v.margin + side;
  return v;
}

int render_motion_picture(const MotionPicture& p, const std::filesystem::path& png) {
  if (auto why = p.Validate(); !why.empty()) throw Error({png.string()}, "picture: " + why);
  const JointPositions& m = *p.motion;
  Canvas c(p.width, p.height);
  const TopView v = top_view(p);
  const double side = v.bottom - v.margin;
  // Long prompts shrink the title rather than run into the side view's.
  c.text({v.margin, 24}, p.title.empty() ? "top view (x right, z up)" : p.title + ": top view (x right, z up)", kInk, 14,
         p.width / 2.0 - v.margin);
  // Metre grid.
  for (double g = std::ceil(v.x0); g <= v.x0 + side / v.scale; g += 1) c.polyline({v.pixel(g, v.z0), v.pixel(g, v.z0 + side / v.scale)}, kGrid, 1);
  for (double g = std::ceil(v.z0); g <= v.z0 + side / v.scale; g += 1) c.polyline({v.pixel(v.x0, g), v.pixel(v.x0 + side / v.scale, g)}, kGrid, 1);
  // Scene footprint: each 5 cm cell shaded by the top of the obstacle above it (dark = tall).
  if (p.scene) {
    const double cell = std::max(0.05, 2.0 / v.scale);
    for (double x = v.x0; x < v.x0 + side / v.scale; x += cell)
      for (double z = v.z0; z < v.z0 + side / v.scale; z += cell) {
        double top = -1;
        for (double y = 2.45; y > 0.04; y -= 0.1)
          if (obstacle_sdf(*p.scene, x + cell / 2, y, z + cell / 2) < 0) {
            top = y;
            break;
          }
        if (top < 0) continue;
        const double shade = 0.80 - 0.45 * std::min(1.0, top / 2.0);
        c.rect(v.pixel(x, z + cell), v.pixel(x + cell, z), {shade, shade, shade, 1}, true);
      }
  }
  int violations = 0;
  if (p.spec)
    for (const auto& g : p.spec->goals) {
      if (g.type == goals::GoalType::kRegionBox) {
        const double x0 = std::max(g.box_min[0], v.x0 - 1), x1 = std::min(g.box_max[0], v.x0 + side / v.scale + 1);
        const double z0 = std::max(g.box_min[2], v.z0 - 1), z1 = std::min(g.box_max[2], v.z0 + side / v.scale + 1);
        c.rect(v.pixel(x0, z1), v.pixel(x1, z0), kRegion, false, 2);
      } else if (g.type == goals::GoalType::kRegionPolygon && !g.polygon.empty()) {
        std::vector<Point> poly;
        for (const auto& q : g.polygon) poly.push_back(v.pixel(q[0], q[1]));
        poly.push_back(poly.front());
        c.polyline(poly, kRegion, 2);
      } else if (g.type == goals::GoalType::kWaypoint) {
        for (const auto& t : g.targets) c.circle(v.pixel(t[0], t[2]), std::max(4.0, g.tolerance * v.scale), kTarget, false);
      } else if (g.type == goals::GoalType::kTrajectory) {
        std::vector<Point> line;
        for (const auto& t : g.targets) line.push_back(v.pixel(t[0], t[2]));
        c.polyline(line, kTarget, 2, true);
      }
    }
  if (!p.route.empty()) {
    std::vector<Point> r;
    for (const auto& q : p.route) r.push_back(v.pixel(q[0], q[1]));
    c.polyline(r, kRouteColour, 2.5, true);
  }
  for (int foot : {smpl22::kLeftFoot, smpl22::kRightFoot}) {
    std::vector<Point> f;
    f.reserve(size_t(m.frames));
    for (int t = 0; t < m.frames; ++t) f.push_back(v.pixel(m.at(t, foot)[0], m.at(t, foot)[2]));
    c.polyline(f, kFoot, 1);
  }
  std::vector<Point> pelvis;
  pelvis.reserve(size_t(m.frames));
  for (int t = 0; t < m.frames; ++t) pelvis.push_back(v.pixel(m.at(t, smpl22::kPelvis)[0], m.at(t, smpl22::kPelvis)[2]));
  c.polyline(pelvis, kPelvisColour, 3);
  c.circle(pelvis.front(), 5, kPelvisColour);
  // Violations: joints inside an obstacle, or outside a region box over its frames.
  for (int t = 0; t < m.frames; ++t)
    for (int k = 0; k < m.joints; ++k) {
      const float* q = m.at(t, k);
      bool bad = p.scene && obstacle_sdf(*p.scene, q[0], q[1], q[2]) < 0;
      if (p.spec)
        for (const auto& g : p.spec->goals)
          if (g.type == goals::GoalType::kRegionBox && std::binary_search(g.frames.begin(), g.frames.end(), t) &&
              std::find(g.joints.begin(), g.joints.end(), k) != g.joints.end() && !in_box(g, q))
            bad = true;
      if (bad) c.circle(v.pixel(q[0], q[2]), 2.5, kViolationColour), ++violations;
    }
  // Side view: heights over time.
  const double L = p.width / 2.0 + v.margin, R = p.width - v.margin, top = v.margin, bottom = v.bottom;
  const double y_max = 2.2;
  auto sp = [&](double frame, double y) { return Point{L + (R - L) * frame / std::max(1, m.frames - 1), bottom - (bottom - top) * y / y_max}; };
  c.text({L, 24}, "side view: head (blue) and pelvis (grey) height over frames; targets orange, ceiling red", kInk, 14);
  for (double y = 0; y <= y_max + 1e-9; y += 0.5) {
    c.polyline({sp(0, y), sp(m.frames - 1, y)}, kGrid, 1);
    c.text({L - 32, sp(0, y)[1] + 4}, fixed(y, 1), kInk, 11);
  }
  if (p.scene && !p.scene->ceiling.values.empty()) {
    std::vector<Point> ceil;
    for (int t = 0; t < m.frames; ++t) {
      const double h = p.scene->ceiling.lookup(m.at(t, smpl22::kHead)[0], m.at(t, smpl22::kHead)[2], nullptr, nullptr);
      if (h < y_max) ceil.push_back(sp(t, h));
      else if (ceil.size() > 1) c.polyline(ceil, kCeiling, 2), ceil.clear();
      else ceil.clear();
    }
    c.polyline(ceil, kCeiling, 2);
  }
  for (int k : {smpl22::kPelvis, smpl22::kHead}) {
    std::vector<Point> h;
    h.reserve(size_t(m.frames));
    for (int t = 0; t < m.frames; ++t) h.push_back(sp(t, m.at(t, k)[1]));
    c.polyline(h, k == smpl22::kHead ? kPelvisColour : Rgba{0.5, 0.5, 0.5, 1}, 2);
  }
  if (p.spec)
    for (const auto& g : p.spec->goals)
      if (g.type == goals::GoalType::kJointHeight)
        for (int f : g.frames) {
          const Point q = sp(f, g.value);
          c.rect({q[0] - 4, q[1] - 1.5}, {q[0] + 4, q[1] + 1.5}, kTarget, true);
        }
  c.text({L, bottom + 20}, "frame 0 .. " + std::to_string(m.frames - 1) + " (20 fps)", kInk, 11);
  c.save_png(png);
  return violations;
}

}  // namespace maskctl::render
