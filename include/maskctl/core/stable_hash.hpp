#pragma once
// FNV-1a 64: a hash that is the same on every machine and run (std::hash is not), for splits
// and checksums.
#include <cstdint>
#include <string_view>

namespace maskctl {

inline uint64_t fnv1a64(std::string_view s, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

uint64_t fnv1a64_bytes(const void* data, size_t n, uint64_t h = 1469598103934665603ull);

}  // namespace maskctl
