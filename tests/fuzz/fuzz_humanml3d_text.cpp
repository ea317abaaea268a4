// HumanML3D caption lines (caption#tokens#start#end) and split files.
#include "fuzz_common.hpp"
#include "maskctl/data/humanml3d_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) {
  auto s = maskctl::fuzz::bytes(d, n);
  maskctl::fuzz::guarded([&] { (void)maskctl::data::parse_caption_lines(s, "fuzz.txt"); });
  return maskctl::fuzz::guarded([&] { (void)maskctl::data::parse_split_file(s, "train.txt"); });
}
