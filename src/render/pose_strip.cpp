#include "maskctl/render/pose_strip.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::render {

namespace {

constexpr Rgba kStripInk{0.15, 0.15, 0.15, 1}, kStripGround{0.70, 0.70, 0.70, 1}, kJointDot{0.25, 0.25, 0.25, 1};
constexpr double kFigureHeight = 2.1, kFigureWidth = 1.4;  // metres a slot holds

bool is_left(int joint) { return smpl22::kNames[size_t(joint)].starts_with("left_"); }
bool is_right(int joint) { return smpl22::kNames[size_t(joint)].starts_with("right_"); }

// The body's left and forward directions at frame t, horizontal: from the hips and the shoulders,
// so a twisted spine still gives one facing.
struct Facing {
  double left[2] = {1, 0}, forward[2] = {0, 1};  // (x, z)
};
Facing facing(const JointPositions& m, int t) {
  double ax = 0, az = 0;
  for (auto [l, r] : {std::pair{smpl22::kLeftHip, smpl22::kRightHip}, std::pair{smpl22::kLeftShoulder, smpl22::kRightShoulder}}) {
    ax += m.at(t, l)[0] - m.at(t, r)[0];
    az += m.at(t, l)[2] - m.at(t, r)[2];
  }
  Facing f;
  const double n = std::hypot(ax, az);
  if (!(n > 1e-6)) return f;
  f.left[0] = ax / n, f.left[1] = az / n;
  // left x up = forward, for +x left, +y up, +z forward.
  f.forward[0] = -f.left[1], f.forward[1] = f.left[0];
  return f;
}

std::string frame_label(int frame, double change) {
  std::ostringstream s;
  s << "f " << frame << "  " << std::fixed << std::setprecision(0) << 100 * change << "%";
  return s.str();
}

}  // namespace

std::string PoseStrip::Validate() const {
  if (rows.empty()) return "at least one row (a motion and a view) is required";
  for (const auto& r : rows)
    if (!r.motion || r.motion->frames < 1 || r.motion->joints != smpl22::kJoints) return "every row needs a motion of [T, 22, 3]";
  if (frames.empty() && (poses < 1 || poses > 64)) return "poses must be 1..64";
  if (frames.size() > 64) return "at most 64 frames";
  int longest = 0;
  for (const auto& r : rows) longest = std::max(longest, r.motion->frames);
  for (int f : frames) {
    if (f < 0) return "frames must not be negative";
    // A shorter row draws its last frame there; past every row it was drawn as the last frame.
    if (f >= longest) return "frame " + std::to_string(f) + " is past the motion's " + std::to_string(longest) + " frames (0.." + std::to_string(longest - 1) + ")";
  }
  if (!(stretch_tolerance > 0)) return "the stretch tolerance must be above 0";
  if (width < 300 || width > 8000 || row_height < 120 || row_height > 2000) return "picture size must be 300..8000 wide, rows 120..2000 high";
  if (strip_height(*this) > 8000) return "too many rows for an 8000-pixel picture";
  return "";
}

std::vector<int> strip_frames(const PoseStrip& strip, int frames) {
  std::vector<int> out;
  if (!strip.frames.empty()) {
    for (int f : strip.frames) out.push_back(std::min(f, frames - 1));
    return out;
  }
  const int n = std::min(strip.poses, frames);
  for (int i = 0; i < n; ++i) out.push_back(n == 1 ? 0 : int(std::lround(double(i) * (frames - 1) / (n - 1))));
  return out;
}

int strip_height(const PoseStrip& strip) { return 36 + strip.row_height * int(strip.rows.size()) + 24; }

StripLayout strip_layout(const PoseStrip& strip) {
  StripLayout l;
  const int slots = strip.frames.empty() ? strip.poses : int(strip.frames.size());
  l.slot_width = (strip.width - l.label_width - 12) / std::max(1, slots);
  l.row_height = strip.row_height;
  l.scale = std::min((strip.row_height - 40) / kFigureHeight, l.slot_width / kFigureWidth);
  l.ground_offset = strip.row_height - 28;
  return l;
}

PoseStripResult render_pose_strip(const PoseStrip& strip, const std::filesystem::path& png) {
  if (auto why = strip.Validate(); !why.empty()) throw Error({png.string()}, "pose strip: " + why);
  const StripLayout l = strip_layout(strip);
  Canvas c(strip.width, strip_height(strip));
  c.text({12, 24}, strip.title.empty() ? std::string("poses") : strip.title, kStripInk, 14, strip.width - 24);
  PoseStripResult result;
  for (size_t r = 0; r < strip.rows.size(); ++r) {
    const PoseRow& row = strip.rows[r];
    const JointPositions& m = *row.motion;
    const std::vector<double> change = eval::bone_length_changes(m);
    const int ri = int(r);
    c.text({12, l.top + l.row_height * ri + l.ground_offset / 2}, row.label, kStripInk, 12, l.label_width - 16);
    c.text({12, l.top + l.row_height * ri + l.ground_offset / 2 + 16}, row.view == PoseView::kSide ? "(side)" : "(front)", kStripInk, 11);
    const std::vector<int> frames = strip_frames(strip, m.frames);
    for (size_t s = 0; s < frames.size(); ++s) {
      const int t = frames[s], si = int(s);
      const Facing f = facing(m, t);
      const float* pelvis = m.at(t, smpl22::kPelvis);
      // The view's horizontal axis; depth decides which side is drawn over the other.
      const double* axis = row.view == PoseView::kSide ? f.forward : f.left;
      auto px = [&](int k) {
        const float* p = m.at(t, k);
        return l.pixel(ri, si, (p[0] - pelvis[0]) * axis[0] + (p[2] - pelvis[2]) * axis[1], p[1]);
      };
      const double half = l.slot_width * 0.45;
      c.polyline({l.pixel(ri, si, -half / l.scale, 0), l.pixel(ri, si, half / l.scale, 0)}, kStripGround, 1);
      double worst = 0;
      // Seen from the right, the left limbs are behind and drawn first; from the front, the limbs
      // go over the trunk.
      auto layer = [&](int k) {
        if (row.view == PoseView::kFront) return is_left(k) || is_right(k) ? 1 : 0;
        return is_left(k) ? 0 : is_right(k) ? 2 : 1;
      };
      for (int pass = 0; pass < 3; ++pass)
        for (int k = 1; k < smpl22::kJoints; ++k) {
          if (layer(k) != pass) continue;
          const double ch = change[size_t(t) * smpl22::kJoints + size_t(k)];
          worst = std::max(worst, std::abs(ch));
          const bool stretched = std::abs(ch) > strip.stretch_tolerance;
          result.stretched_bones += stretched ? 1 : 0;
          const Rgba colour = stretched ? kStretchedBoneColour : is_left(k) ? kLeftLimbColour : is_right(k) ? kRightLimbColour : kStripInk;
          c.polyline({px(smpl22::kParents[size_t(k)]), px(k)}, colour, stretched ? 4 : 2.5);
        }
      for (int k = 0; k < smpl22::kJoints; ++k) c.circle(px(k), 1.8, kJointDot);
      c.circle(px(smpl22::kHead), std::max(3.0, 0.09 * l.scale), kStripInk, false);
      result.max_change = std::max(result.max_change, worst);
      const Point label = l.pixel(ri, si, 0, 0);
      c.text({label[0] - 24, label[1] + 16}, frame_label(t, worst), worst > strip.stretch_tolerance ? kStretchedBoneColour : kStripInk, 10);
    }
    result.frames.push_back(frames);
  }
  std::ostringstream legend;
  legend << "left limbs blue, right orange; bones more than " << std::fixed << std::setprecision(0) << 100 * strip.stretch_tolerance
         << "% off their median length red; under each figure its frame (" << kMotionFps << " fps) and its largest bone-length change";
  c.text({12, double(strip_height(strip) - 8)}, legend.str(), kStripInk, 11, strip.width - 24);
  c.save_png(png);
  return result;
}

}  // namespace maskctl::render
