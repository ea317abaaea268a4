#pragma once
// A strip of stick figures at fixed frames, for judging bodies as an animator does: a forearm that
// stretches, a spine that folds, a body that sinks or floats. The paths and heights of
// motion_picture.hpp hide all three. Each row is one motion in one view. Every figure is drawn in
// its own frame's facing, with its pelvis over the slot's centre and its real height above the
// ground line. Bones more than `stretch_tolerance` off their median length over the motion are red.
#include <filesystem>
#include <string>
#include <vector>

#include "maskctl/render/canvas.hpp"
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::render {

// kSide: seen from the body's right, facing the right of the picture. kFront: the body faces the
// viewer, so its left is on the picture's right.
enum class PoseView { kSide, kFront };

struct PoseRow {
  const JointPositions* motion = nullptr;  // [T, 22, 3], required
  std::string label;
  PoseView view = PoseView::kSide;
};

struct PoseStrip {
  std::vector<PoseRow> rows;        // at least one
  std::vector<int> frames;          // frames to draw in every row; empty: `poses` evenly spaced, ends included
  int poses = 8;
  double stretch_tolerance = 0.10;  // 0.10 = a bone 10% off its median length is drawn red
  std::string title;
  int width = 1600, row_height = 300;
  std::string Validate() const;
};

// The frames a row of `frames` frames shows: `strip.frames` clamped to the row, or evenly spaced.
std::vector<int> strip_frames(const PoseStrip& strip, int frames);

// Where a figure's points land: u metres along the view's horizontal axis from the pelvis, y metres
// above the ground.
struct StripLayout {
  double label_width = 120, top = 36, slot_width = 0, scale = 0, row_height = 0, ground_offset = 0;
  Point pixel(int row, int slot, double u, double y) const {
    return {label_width + slot_width * (slot + 0.5) + u * scale, top + row_height * row + ground_offset - y * scale};
  }
};
StripLayout strip_layout(const PoseStrip& strip);
int strip_height(const PoseStrip& strip);

// Colours the tests look for.
inline constexpr Rgba kLeftLimbColour{0.10, 0.35, 0.85, 1}, kRightLimbColour{0.95, 0.50, 0.05, 1}, kStretchedBoneColour{0.90, 0.10, 0.10, 1};

struct PoseStripResult {
  std::vector<std::vector<int>> frames;  // per row
  int stretched_bones = 0;               // drawn bone-frames beyond the tolerance
  double max_change = 0;                 // largest |change| among the drawn bones
};

// Draws the strip and writes `png` whole or not at all.
PoseStripResult render_pose_strip(const PoseStrip& strip, const std::filesystem::path& png);

}  // namespace maskctl::render
