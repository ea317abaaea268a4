#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/forward_kinematics.hpp"
#include "test_util.hpp"

using namespace maskctl;

static const char* kTwoJoint = R"(HIERARCHY
ROOT root
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT child
  {
    OFFSET 1 0 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 0 2 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.05
0 0 0 0 0 0 0 0 0
10 20 30 90 0 0 0 0 90
)";

TEST(Bvh, ParsesHierarchyAndChannels) {
  BvhClip c = parse_bvh(kTwoJoint, "two.bvh");
  ASSERT_EQ(c.skeleton.joints.size(), 3u);
  EXPECT_EQ(c.skeleton.joints[1].parent, 0);
  EXPECT_TRUE(c.skeleton.joints[2].end_site);
  EXPECT_EQ(c.skeleton.channel_count(), 9);
  EXPECT_EQ(c.frames, 2);
  EXPECT_DOUBLE_EQ(c.frame_time, 0.05);
}

TEST(Bvh, ForwardKinematicsByHand) {
  JointPositions p = forward_kinematics(parse_bvh(kTwoJoint, "two.bvh"));
  // Frame 0: rest pose. child at (1,0,0); end at (1,2,0).
  EXPECT_NEAR(p.at(0, 1)[0], 1, 1e-6);
  EXPECT_NEAR(p.at(0, 2)[1], 2, 1e-6);
  // Frame 1: root at (10,20,30) turned 90 deg about z: child offset (1,0,0) -> (0,1,0).
  EXPECT_NEAR(p.at(1, 1)[0], 10, 1e-5);
  EXPECT_NEAR(p.at(1, 1)[1], 21, 1e-5);
  // child turns a further 90 deg about z: end offset (0,2,0) -> (-2,0,0) locally, then the
  // root's 90 deg: (-2,0,0) -> (0,-2,0). End = (10, 21-2, 30).
  EXPECT_NEAR(p.at(1, 2)[0], 10, 1e-5);
  EXPECT_NEAR(p.at(1, 2)[1], 19, 1e-5);
  EXPECT_NEAR(p.at(1, 2)[2], 30, 1e-5);
}

TEST(Bvh, EulerOrderMatters) {
  // Same angles, two orders: ZX vs XZ give different results, as intrinsic products must.
  std::string zx = std::string(kTwoJoint);
  std::string xz = zx;
  xz.replace(xz.find("Zrotation Xrotation Yrotation"), 29, "Xrotation Zrotation Yrotation");
  auto set_frame = [](std::string s) {
    s.replace(s.rfind("10 20 30 90 0 0 0 0 90"), 22, "0 0 0 90 90 0 0 0 0");
    return s;
  };
  JointPositions a = forward_kinematics(parse_bvh(set_frame(zx), "a")), b = forward_kinematics(parse_bvh(set_frame(xz), "b"));
  // ZX (values: Z=90, X=90): Rz(90) Rx(90) (0,2,0) relative to child at... check end site.
  Eigen::Matrix3d Rz = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Matrix3d Rx = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::Vector3d endA = Rz * Rx * (Eigen::Vector3d(1, 0, 0) + Eigen::Vector3d(0, 2, 0));
  // In "xz" the channel values are read in file order: X=90, Z=90.
  Eigen::Vector3d endB = Rx * Rz * (Eigen::Vector3d(1, 0, 0) + Eigen::Vector3d(0, 2, 0));
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(a.at(1, 2)[c], endA[c], 1e-5);
    EXPECT_NEAR(b.at(1, 2)[c], endB[c], 1e-5);
  }
}

TEST(Bvh, WriteReadRoundTrip) {
  BvhClip c = parse_bvh(kTwoJoint, "two.bvh");
  BvhClip d = parse_bvh(format_bvh(c), "again.bvh");
  ASSERT_EQ(d.skeleton.joints.size(), c.skeleton.joints.size());
  for (size_t i = 0; i < c.values.size(); ++i) EXPECT_NEAR(d.values[i], c.values[i], 1e-6);
  EXPECT_EQ(d.skeleton.joints[1].channels, c.skeleton.joints[1].channels);
}

static std::string error_of(const std::string& text) {
  try {
    parse_bvh(text, "bad.bvh");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Bvh, MalformedFilesNameFileAndLine) {
  std::string s = kTwoJoint;
  EXPECT_NE(error_of(s.substr(0, s.size() - 10)).find("bad.bvh:"), std::string::npos);  // truncated motion
  std::string nochan = s;
  nochan.replace(nochan.find("Xrotation Yrotation Zrotation"), 9, "Wrotation");
  std::string e = error_of(nochan);
  EXPECT_NE(e.find("bad.bvh:9"), std::string::npos) << e;
  EXPECT_NE(e.find("channel name"), std::string::npos) << e;
  std::string nonnum = s;
  nonnum.replace(nonnum.find("OFFSET 1 0 0"), 12, "OFFSET 1 x 0");
  e = error_of(nonnum);
  EXPECT_NE(e.find("bad.bvh:8"), std::string::npos) << e;
  EXPECT_NE(error_of("HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n").find("end of file"), std::string::npos);
  EXPECT_NE(error_of("").find("HIERARCHY"), std::string::npos);
  std::string frames = s;
  frames.replace(frames.find("Frames: 2"), 9, "Frames: 2000000");
  EXPECT_NE(error_of(frames).find("cannot fit"), std::string::npos);
  std::string huge = s;
  huge.replace(huge.find("Frames: 2"), 9, "Frames: 2000000000");
  EXPECT_NE(error_of(huge).find("limit"), std::string::npos);
  std::string extra = s + "1 2 3\n";
  EXPECT_NE(error_of(extra).find("more values"), std::string::npos);
  std::string nan = s;
  nan.replace(nan.rfind("90"), 2, "nan");
  EXPECT_NE(error_of(nan).find("non-finite"), std::string::npos);
}

TEST(Bvh, ByteOrderMarkAndKeywordCaseAreThoseOfOtherExporters) {
  // A Windows tool's UTF-8 mark, "End site", lower-case keywords and channel names, "Frames:2":
// the same clip.
  std::string odd = "\xEF\xBB\xBF" + std::string(kTwoJoint);
  for (const char* kw : {"HIERARCHY", "ROOT", "JOINT", "OFFSET", "CHANNELS", "MOTION", "Frames", "Frame Time"}) {
    for (size_t at = odd.find(kw); at != std::string::npos; at = odd.find(kw, at + 1))
      for (size_t i = 0; i < std::string(kw).size(); ++i) odd[at + i] = char(std::tolower(static_cast<unsigned char>(odd[at + i])));
  }
  odd.replace(odd.find("End Site"), 8, "End site");
  odd.replace(odd.find("frames: 2"), 9, "frames:2");                   // the count glued on
  odd.replace(odd.find("frame time: 0.05"), 16, "frame time :0.05");   // a space before the colon
  odd.replace(odd.find("Xrotation Yrotation Zrotation"), 9, "XROTATION");
  ASSERT_EQ(odd.find("HIERARCHY"), std::string::npos);
  BvhClip a = parse_bvh(kTwoJoint, "a.bvh"), b = parse_bvh(odd, "b.bvh");
  ASSERT_EQ(b.skeleton.joints.size(), a.skeleton.joints.size());
  EXPECT_TRUE(b.skeleton.joints[2].end_site);
  EXPECT_EQ(b.skeleton.joints[1].channels, a.skeleton.joints[1].channels);
  EXPECT_EQ(b.values, a.values);
  EXPECT_EQ(b.frames, 2);
  EXPECT_EQ(b.source, "b.bvh");
}

TEST(Bvh, ValuesTooLargeForSinglePrecisionJointsAreRefused) {
  // 1e300 is a finite double but inf as the float joints hold it, and NaN after FK.
  std::string s = kTwoJoint;
  s.replace(s.rfind("10 20 30"), 2, "1e300");
  std::string e = error_of(s);
  EXPECT_NE(e.find("bad.bvh:20"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  std::string off = kTwoJoint;
  off.replace(off.find("OFFSET 1 0 0"), 12, "OFFSET 1 -2e7 0");
  e = error_of(off);
  EXPECT_NE(e.find("bad.bvh:8"), std::string::npos) << e;
  EXPECT_NE(e.find("OFFSET"), std::string::npos) << e;
  std::string count = kTwoJoint;
  count.replace(count.find("CHANNELS 3"), 10, "CHANNELS 2.5");
  EXPECT_NE(error_of(count).find("an integer in 0..6, found 2.5"), std::string::npos) << error_of(count);
  // A value at the bound still reads.
  std::string edge = kTwoJoint;
  edge.replace(edge.rfind("10 20 30"), 2, "1e7");
  EXPECT_DOUBLE_EQ(parse_bvh(edge, "edge.bvh").values[9], 1e7);
}

TEST(Bvh, ReadsRealSampleClips) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data at " << dir;
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".bvh") continue;
    BvhClip c = read_bvh(e.path());
    EXPECT_EQ(c.skeleton.find("Hips"), 1);
    EXPECT_GT(c.frames, 10);
    EXPECT_NEAR(c.frame_time, 1.0 / 30, 1e-4);
    ++n;
  }
  EXPECT_EQ(n, 13);
}
