#include "fuzz_common.hpp"
#include "maskctl/core/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) {
  return maskctl::fuzz::guarded([&] { (void)maskctl::parse_npy(maskctl::fuzz::bytes(d, n), "fuzz.npy"); });
}
