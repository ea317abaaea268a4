#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>

#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/skeleton/joints_plausibility.hpp"
#include "maskctl/skeleton/motion_export.hpp"
#include "maskctl/skeleton/smpl22.hpp"
#include "test_util.hpp"

using namespace maskctl;

TEST(Npy, HeaderMatchesNumpyLayout) {
  float d[6] = {1, 2, 3, 4, 5, 6};
  std::string b = encode_npy({2, 3}, d);
  // numpy 1.x writes exactly this header for np.zeros((2,3), np.float32), padded to 64 bytes.
  ASSERT_EQ(b.substr(0, 6), "\x93NUMPY");
  EXPECT_EQ(b[6], 1);
  size_t hlen = size_t(uint8_t(b[8])) | size_t(uint8_t(b[9])) << 8;
  EXPECT_EQ((10 + hlen) % 64, 0u);
  EXPECT_NE(b.find("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"), std::string::npos);
  EXPECT_EQ(b.size(), 10 + hlen + 24);
  EXPECT_EQ(b.back(), std::string(reinterpret_cast<char*>(&d[5]), 4).back());
}

TEST(Npy, RoundTripAndOneDim) {
  auto dir = test::temp_dir("npy");
  std::vector<float> v = {0.5f, -1.f, 3.25f};
  write_npy(dir / "a.npy", {3}, v.data());
  NpyArray a = read_npy(dir / "a.npy");
  ASSERT_EQ(a.shape, std::vector<int64_t>{3});
  EXPECT_EQ(a.data, v);
}

TEST(Npy, RejectsBadInput) {
  float d[4] = {1, 2, 3, 4};
  std::string good = encode_npy({2, 2}, d);
  EXPECT_THROW(parse_npy("hello", "x.npy"), Error);
  EXPECT_THROW(parse_npy(good.substr(0, good.size() - 3), "x.npy"), Error);  // truncated data
  std::string f8 = good;
  f8.replace(f8.find("<f4"), 3, "<i4");
  EXPECT_THROW(parse_npy(f8, "x.npy"), Error);
  std::string huge = good;
  huge.replace(huge.find("(2, 2)"), 6, "(99999999999, 99999999999)");
  try {
    parse_npy(huge, "big.npy");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("big.npy"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("limit"), std::string::npos);
  }
}

namespace {
// A .npy file written by hand: the header numpy 1.x writes, then the raw bytes.
std::string npy_bytes(const std::string& descr, bool fortran, const std::string& shape, const std::string& payload) {
  std::string h = "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape + ", }";
  h += std::string(63 - (10 + h.size()) % 64, ' ') + "\n";
  return std::string("\x93NUMPY\x01\x00", 8) + char(h.size() & 0xff) + char(h.size() >> 8) + h + payload;
}
}  // namespace

TEST(Npy, FortranOrderAndBigEndianReadAsTheSameArray) {
  // [[1, 2, 3], [4, 5, 6]] as float32: column-major the file holds 1 4 2 5 3 6.
  auto f32 = [](std::initializer_list<float> v) {
    std::string s;
    for (float f : v) s.append(reinterpret_cast<const char*>(&f), 4);
    return s;
  };
  const std::vector<float> want = {1, 2, 3, 4, 5, 6};
  NpyArray f = parse_npy(npy_bytes("<f4", true, "(2, 3)", f32({1, 4, 2, 5, 3, 6})), "f.npy");
  EXPECT_EQ(f.shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(f.data, want);
  // Big-endian float32 1.0 is 3f 80 00 00; 2.0 is 40 00 00 00; -0.5 is bf 00 00 00.
  NpyArray be = parse_npy(npy_bytes(">f4", false, "(3,)", std::string("\x3f\x80\x00\x00\x40\x00\x00\x00\xbf\x00\x00\x00", 12)), "be.npy");
  EXPECT_EQ(be.data, (std::vector<float>{1, 2, -0.5f}));
  // Big-endian float64 in Fortran order, rank 3 [2, 2, 2]: element (i, j, k) = 100 i + 10 j + k.
  std::string payload;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        double d = 100 * i + 10 * j + k;
        char raw[8];
        std::memcpy(raw, &d, 8);
        std::reverse(raw, raw + 8);
        payload.append(raw, 8);
      }
  NpyArray r3 = parse_npy(npy_bytes(">f8", true, "(2, 2, 2)", payload), "r3.npy");
  EXPECT_EQ(r3.data, (std::vector<float>{0, 1, 10, 11, 100, 101, 110, 111}));
  // What is still refused names the key and what it found.
  try {
    parse_npy(npy_bytes("<i8", false, "(1,)", std::string(8, '\0')), "i.npy");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'<i8'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("descr"), std::string::npos) << e.what();
  }
  std::string maybe = npy_bytes("<f4", false, "(1,)", f32({1}));
  maybe.replace(maybe.find("False"), 5, "Maybe");
  EXPECT_THROW(parse_npy(maybe, "m.npy"), Error);
}

namespace {
// A body of SMPL-22 joints, pelvis at hip height and head 0.47 m above it (the capture's median),
// walking along +z; the other joints at the pelvis (the check reads pelvis and head only).
JointPositions standing_body(int frames) {
  JointPositions j = JointPositions::zeros(frames, smpl22::kJoints);
  for (int t = 0; t < frames; ++t)
    for (int k = 0; k < smpl22::kJoints; ++k) {
      float* p = j.at(t, k);
      p[0] = 0.1f, p[1] = k == smpl22::kHead ? 1.37f : 0.9f, p[2] = 0.05f * float(t);
    }
  return j;
}
JointPositions transformed(JointPositions j, const std::function<void(float*)>& f) {
  for (int t = 0; t < j.frames; ++t)
    for (int k = 0; k < j.joints; ++k) f(j.at(t, k));
  return j;
}
bool says(const std::vector<std::string>& warnings, const std::string& what) {
  return std::any_of(warnings.begin(), warnings.end(), [&](const std::string& w) { return w.find(what) != std::string::npos; });
}
}  // namespace

// A user's joints in centimetres or Z up read without error and then score every goal wrongly;
// the readers say so. By hand: 0.47 m is 47 cm, 470 mm, 18.5 in.
TEST(JointsPlausibility, UnitsAndUpAxisOfAUsersJointsAreSaid) {
  const JointPositions m = standing_body(30);
  EXPECT_TRUE(joints_plausibility_warnings(m).empty());
  auto scaled = [&](float k) { return transformed(m, [k](float* p) { p[0] *= k, p[1] *= k, p[2] *= k; }); };
  EXPECT_TRUE(joints_plausibility_warnings(scaled(1.8f)).empty());  // a tall body is still metres
  EXPECT_TRUE(says(joints_plausibility_warnings(scaled(100.f)), "centimetres"));
  EXPECT_TRUE(says(joints_plausibility_warnings(scaled(100.f)), "pelvis to head is 47 in the file's units (median), a body's is about 0.47 m"));
  EXPECT_TRUE(says(joints_plausibility_warnings(scaled(1000.f)), "millimetres"));
  EXPECT_TRUE(says(joints_plausibility_warnings(scaled(1.f / 0.0254f)), "inches"));
  auto w = joints_plausibility_warnings(transformed(m, [](float* p) { std::swap(p[1], p[2]), p[1] = -p[1]; }));  // (x, y, z) -> (x, -z, y)
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("+z"), std::string::npos) << w[0];
  EXPECT_TRUE(says(joints_plausibility_warnings(transformed(m, [](float* p) { p[1] = -p[1]; })), "-y"));
  EXPECT_TRUE(says(joints_plausibility_warnings(JointPositions::zeros(5, smpl22::kJoints)), "one point"));
}

TEST(JointsPlausibility, CoordinatesBeyondTenKilometresAreRefusedByTheReader) {
  auto dir = test::temp_dir("npy_far");
  JointPositions m = standing_body(3);
  m.at(1, smpl22::kLeftWrist)[1] = 1e30f;
  write_npy(dir / "far.npy", {3, 22, 3}, m.xyz.data());
  try {
    read_joints_npy(dir / "far.npy");
    FAIL() << "read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("coordinate 1e+30 (frame 1, joint 20)"), std::string::npos) << e.what();
  }
  m.at(1, smpl22::kLeftWrist)[1] = 9e3f;  // 9 km: far, but a coordinate
  write_npy(dir / "near.npy", {3, 22, 3}, m.xyz.data());
  EXPECT_EQ(read_joints_npy(dir / "near.npy").frames, 3);
}
