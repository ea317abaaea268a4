// The weights loader: container, metadata and the libtorch archive inside it.
#include "fuzz_common.hpp"
#include "maskctl/model/checkpoint.hpp"
#include "maskctl/model/tokenizer.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) {
  static maskctl::model::TokenizerConfig cfg = [] {
    maskctl::model::TokenizerConfig c;
    c.width = 8, c.code_dim = 4, c.codes = 4, c.quantizers = 2;
    return c;
  }();
  static maskctl::model::Tokenizer tok(cfg);
  static nlohmann::json expected = cfg.to_json();
  return maskctl::fuzz::guarded([&] {
    (void)maskctl::model::parse_checkpoint(maskctl::fuzz::bytes(d, n), "fuzz.ckpt", "tokenizer", &expected, tok.get(), nullptr);
  });
}
