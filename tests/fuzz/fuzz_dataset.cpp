#include "fuzz_common.hpp"
#include "maskctl/data/dataset_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) {
  return maskctl::fuzz::guarded([&] { (void)maskctl::data::parse_dataset(maskctl::fuzz::bytes(d, n), "dataset.bin"); });
}
