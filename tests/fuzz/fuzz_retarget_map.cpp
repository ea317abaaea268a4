#include "fuzz_common.hpp"
#include "maskctl/skeleton/retarget.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) {
  return maskctl::fuzz::guarded([&] { (void)maskctl::parse_retarget_map(maskctl::fuzz::bytes(d, n), "fuzz_map.yaml"); });
}
