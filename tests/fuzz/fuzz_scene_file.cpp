#include "fuzz_common.hpp"
#include "maskctl/scene/scene_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) {
  return maskctl::fuzz::guarded([&] { (void)maskctl::scene::parse_scene(maskctl::fuzz::bytes(d, n), "/nonexistent/fuzz_scene.yaml"); });
}
