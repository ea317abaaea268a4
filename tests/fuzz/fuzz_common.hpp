#pragma once
// Shared by every libFuzzer target: a maskctl::Error is the expected answer to bad input; any
// other exception escaping a reader is a finding (the user would see no file, line or key).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "maskctl/core/error.hpp"

namespace maskctl::fuzz {

template <class F>
int guarded(F&& f) {
  try {
    f();
  } catch (const maskctl::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finding: exception other than maskctl::Error: %s\n", e.what());
    std::abort();
  }
  return 0;
}

inline std::string bytes(const uint8_t* d, size_t n) { return std::string(reinterpret_cast<const char*>(d), n); }

}  // namespace maskctl::fuzz
