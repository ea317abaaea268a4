#include <gtest/gtest.h>

#include <cmath>

#include "maskctl/core/error.hpp"
#include "maskctl/render/motion_picture.hpp"
#include "maskctl/render/pose_strip.hpp"
#include "maskctl/skeleton/smpl22.hpp"
#include "test_util.hpp"

using namespace maskctl;
using namespace maskctl::render;

namespace {

// A body walking along +z from (0, 0) to (0, 3) over 60 frames, pelvis at 0.9 m, head at 1.4 m.
JointPositions walk() {
  JointPositions m = JointPositions::zeros(60, 22);
  for (int t = 0; t < 60; ++t)
    for (int k = 0; k < 22; ++k) {
      float* p = m.at(t, k);
      p[0] = k == 10 ? 0.1f : k == 11 ? -0.1f : 0.f;
      p[1] = k == 0 ? 0.9f : k == 15 ? 1.4f : k == 10 || k == 11 ? 0.05f : 1.0f;
      p[2] = 3.f * float(t) / 59.f;
    }
  return m;
}

bool close_to(const std::array<unsigned char, 4>& px, const Rgba& c) {
  for (int i = 0; i < 3; ++i)
    if (std::abs(double(px[size_t(i)]) - 255 * c[size_t(i)]) > 40) return false;
  return true;
}

}  // namespace

TEST(Render, PathRouteAndViolationsAreWhereTheyMustBe) {
  auto dir = test::temp_dir("render");
  JointPositions m = walk();
  MotionPicture p;
  p.motion = &m;
  // A route 1 m to the side of the walk, and a region |x| <= 0.05 that the feet (x = +-0.1) leave.
  for (int t = 0; t < 60; ++t) p.route.push_back({1.0, 3.0 * t / 59.0});
  goals::GoalSpec spec;
  goals::Goal box;
  box.type = goals::GoalType::kRegionBox;
  box.joints = {10};
  for (int t = 0; t < 60; ++t) box.frames.push_back(t);
  box.box_min = {-0.05, -1e30, -1e30};
  box.box_max = {0.05, 1e30, 1e30};
  spec.goals.push_back(box);
  p.spec = &spec;
  const int bad = render_motion_picture(p, dir / "walk.png");
  EXPECT_EQ(bad, 60);  // the left foot, every frame
  Image im = read_png(dir / "walk.png");
  ASSERT_EQ(im.width, p.width);
  ASSERT_EQ(im.height, p.height);
  const TopView v = top_view(p);
  // The pelvis path at z = 1.5 (mid-walk) is drawn in the pelvis colour, the route at x = 1 in its own.
  auto at = [&](double x, double z) {
    const Point q = v.pixel(x, z);
    return im.at(int(std::lround(q[0])), int(std::lround(q[1])));
  };
  EXPECT_TRUE(close_to(at(0.0, 1.52), kPelvisColour));
  EXPECT_TRUE(close_to(at(0.1, 1.52), kViolationColour));  // the left foot outside its box
  // The route is dashed: some pixel along a 0.3 m stretch of it has its colour.
  bool route_seen = false;
  for (double z = 1.0; z < 1.3; z += 0.01) route_seen = route_seen || close_to(at(1.0, z), kRouteColour);
  EXPECT_TRUE(route_seen);
  // Far from everything: background.
  EXPECT_TRUE(close_to(at(-0.9, 0.5), {1, 1, 1, 1}));
  EXPECT_THROW(read_png(dir / "missing.png"), Error);
  MotionPicture empty;
  EXPECT_THROW(render_motion_picture(empty, dir / "x.png"), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(Render, ATextWiderThanItsRoomShrinksToFit) {
  // 25 W's at 14 px run about 330 pixels; given 200, no ink lands past x = 10 + 200 (and a pixel of antialiasing).
  auto dir = test::temp_dir("render_text");
  const std::string line(25, 'W');
  auto ink_columns = [&](double max_width) {
    Canvas c(800, 40);
    c.text({10, 24}, line, {0, 0, 0, 1}, 14, max_width);
    c.save_png(dir / "t.png");
    Image im = read_png(dir / "t.png");
    int right = -1;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x)
        if (im.at(x, y)[0] < 128) right = std::max(right, x);
    return right;
  };
  EXPECT_GT(ink_columns(0), 300);  // unbounded
  const int right = ink_columns(200);
  EXPECT_GT(right, 150);  // still drawn, only smaller
  EXPECT_LE(right, 212);
}

namespace {

// A body standing in a T-pose, facing +z (its left is +x), pelvis at 0.95 m: offsets from each
// joint's parent, by hand.
JointPositions t_pose(int frames) {
  const float off[22][3] = {{0, 0.95f, 0},    {0.1f, -0.05f, 0}, {-0.1f, -0.05f, 0}, {0, 0.1f, 0},     {0, -0.4f, 0},
                            {0, -0.4f, 0},    {0, 0.12f, 0},     {0, -0.4f, 0},      {0, -0.4f, 0},    {0, 0.12f, 0},
                            {0, -0.05f, 0.12f}, {0, -0.05f, 0.12f}, {0, 0.2f, 0},    {0.08f, 0.12f, 0}, {-0.08f, 0.12f, 0},
                            {0, 0.12f, 0.02f}, {0.1f, 0, 0},     {-0.1f, 0, 0},      {0.28f, 0, 0},    {-0.28f, 0, 0},
                            {0.25f, 0, 0},    {-0.25f, 0, 0}};
  JointPositions m = JointPositions::zeros(frames, 22);
  for (int t = 0; t < frames; ++t)
    for (int k = 0; k < 22; ++k)
      for (int a = 0; a < 3; ++a) m.at(t, k)[a] = off[k][a] + (k ? m.at(t, smpl22::kParents[size_t(k)])[a] : 0.f);
  return m;
}

}  // namespace

TEST(PoseStrip, AStretchedForearmIsRedOnTheBodysOwnSideWhicheverWayItFaces) {
  auto dir = test::temp_dir("pose_strip");
  for (bool turned : {false, true}) {
    JointPositions m = t_pose(60);
    // Frame 30: the left forearm 0.25 -> 0.35 m (+40%); the median over 60 frames stays 0.25.
    m.at(30, smpl22::kLeftWrist)[0] += 0.1f;
    if (turned)  // a quarter turn about y: facing +x, the body's left is now -z
      for (int t = 0; t < 60; ++t)
        for (int k = 0; k < 22; ++k) {
          float* p = m.at(t, k);
          const float x = p[0], z = p[2];
          p[0] = z, p[2] = -x;
        }
    PoseStrip s;
    s.rows = {{&m, "t-pose", PoseView::kFront}};
    s.frames = {10, 30};
    const auto r = render_pose_strip(s, dir / "front.png");
    EXPECT_EQ(r.stretched_bones, 1);
    EXPECT_NEAR(r.max_change, 0.4, 1e-5);
    ASSERT_EQ(r.frames.size(), 1u);
    EXPECT_EQ(r.frames[0], (std::vector<int>{10, 30}));
    Image im = read_png(dir / "front.png");
    const StripLayout l = strip_layout(s);
    auto at = [&](int slot, double u, double y) {
      const Point q = l.pixel(0, slot, u, y);
      return im.at(int(std::lround(q[0])), int(std::lround(q[1])));
    };
    // Left forearm mid-bone: x = 0.08 + 0.1 + 0.28 + half the forearm, at the arms' height 1.41 m.
    // Seen from the front the body's left is on the picture's right.
    EXPECT_TRUE(close_to(at(1, 0.46 + 0.175, 1.41), kStretchedBoneColour)) << "turned " << turned;
    EXPECT_TRUE(close_to(at(0, 0.46 + 0.125, 1.41), kLeftLimbColour)) << "turned " << turned;
    EXPECT_TRUE(close_to(at(1, -(0.46 + 0.125), 1.41), kRightLimbColour)) << "turned " << turned;
    EXPECT_TRUE(close_to(at(1, 0.3, 0.6), {1, 1, 1, 1}));  // beside the legs: background
  }
}

TEST(PoseStrip, SeenFromTheRightTheRightFootIsInFrontAndPointsForward) {
  auto dir = test::temp_dir("pose_strip_side");
  JointPositions m = t_pose(20);
  PoseStrip s;
  s.rows = {{&m, "side", PoseView::kSide}};
  s.poses = 3;
  const auto r = render_pose_strip(s, dir / "side.png");
  EXPECT_EQ(r.stretched_bones, 0);
  EXPECT_EQ(r.frames[0], (std::vector<int>{0, 10, 19}));
  Image im = read_png(dir / "side.png");
  const StripLayout l = strip_layout(s);
  // Ankle -> foot runs forward 0.12 m and down 0.05 m from y = 0.10: mid-bone (0.06, 0.075), both
  // feet at the same place, the right one drawn over the left.
  const Point q = l.pixel(0, 1, 0.06, 0.075);
  EXPECT_TRUE(close_to(im.at(int(std::lround(q[0])), int(std::lround(q[1]))), kRightLimbColour));
  const Point behind = l.pixel(0, 1, -0.06, 0.075);  // a mirror image would put the foot here
  EXPECT_TRUE(close_to(im.at(int(std::lround(behind[0])), int(std::lround(behind[1]))), {1, 1, 1, 1}));
}

TEST(PoseStrip, BadRequestsAreRefusedAndWriteNothing) {
  auto dir = test::temp_dir("pose_strip_bad");
  JointPositions m = t_pose(5), wrong = JointPositions::zeros(5, 21);
  PoseStrip none;
  EXPECT_THROW(render_pose_strip(none, dir / "a.png"), Error);
  PoseStrip bad_joints;
  bad_joints.rows = {{&wrong, "x", PoseView::kSide}};
  EXPECT_THROW(render_pose_strip(bad_joints, dir / "a.png"), Error);
  PoseStrip bad_frames;
  bad_frames.rows = {{&m, "x", PoseView::kSide}};
  bad_frames.frames = {-1};
  EXPECT_THROW(render_pose_strip(bad_frames, dir / "a.png"), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "a.png"));
  // A frame past a shorter row's end shows that row's last one; past every row's end it is refused
  // (it was drawn as the last frame, labelled as the last frame, without a word).
  PoseStrip past;
  past.rows = {{&m, "x", PoseView::kSide}};
  past.frames = {2, 99};
  EXPECT_EQ(strip_frames(past, 3), (std::vector<int>{2, 2}));
  EXPECT_NE(past.Validate().find("frame 99 is past the motion's 5 frames (0..4)"), std::string::npos) << past.Validate();
  EXPECT_THROW(render_pose_strip(past, dir / "a.png"), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "a.png"));
}
