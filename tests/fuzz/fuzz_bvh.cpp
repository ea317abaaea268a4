#include "fuzz_common.hpp"
#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/forward_kinematics.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) {
  return maskctl::fuzz::guarded([&] {
    maskctl::BvhLimits lim;
    lim.max_frames = 2000;  // keeps one input well under a second
    auto clip = maskctl::parse_bvh(maskctl::fuzz::bytes(d, n), "fuzz.bvh", lim);
    (void)maskctl::forward_kinematics(clip);
  });
}
