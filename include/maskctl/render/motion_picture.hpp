#pragma once
// Pictures of a motion against its goals, for a person to look at: a top view (the scene's
// footprint shaded by height, the pelvis and feet paths, the planned route, regions, waypoints and
// trajectory targets, colliding joints in red) and a side view (head and pelvis height over time
// with the joint-height targets and the ceiling above the head). Plain data in, a PNG out.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "maskctl/goals/goal_spec.hpp"
#include "maskctl/render/canvas.hpp"
#include "maskctl/scene/baked_scene.hpp"
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::render {

struct MotionPicture {
  const JointPositions* motion = nullptr;         // [T, 22, 3], required
  const goals::GoalSpec* spec = nullptr;          // optional
  const scene::BakedScene* scene = nullptr;       // optional
  std::vector<std::array<double, 2>> route;       // planned pelvis xz per frame, optional
  std::string title;
  int width = 1400, height = 700;
  std::string Validate() const;
};

// World xz -> pixels of the top view (the left square of the picture).
struct TopView {
  double scale = 1, x0 = 0, z0 = 0;  // pixel = (margin + (x - x0) * scale, bottom - (z - z0) * scale)
  double margin = 40, bottom = 0;
  Point pixel(double x, double z) const { return {margin + (x - x0) * scale, bottom - (z - z0) * scale}; }
};
TopView top_view(const MotionPicture& p);

// Colours the tests look for.
inline constexpr Rgba kPelvisColour{0.10, 0.35, 0.85, 1}, kRouteColour{0.55, 0.15, 0.70, 1}, kViolationColour{0.90, 0.10, 0.10, 1};

// Draws both views and writes `png` whole or not at all. Returns how many joint-frames were drawn
// as violations (inside an obstacle or outside a region box).
int render_motion_picture(const MotionPicture& p, const std::filesystem::path& png);

}  // namespace maskctl::render
