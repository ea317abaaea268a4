#include <gtest/gtest.h>

#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"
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
