#pragma once
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <unistd.h>
#include <string>

#include "maskctl/skeleton/motion.hpp"

namespace maskctl::test {

// ../shared/data next to the source tree, or $MASKCTL_DATA.
inline std::filesystem::path data_root() {
  if (const char* d = std::getenv("MASKCTL_DATA")) return d;
  return std::filesystem::path(MASKCTL_SOURCE_DIR) / ".." / "shared" / "data";
}
inline std::filesystem::path sample_dir() { return data_root() / "bandai-namco-research-motion" / "sample"; }

inline std::filesystem::path temp_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("maskctl_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

inline double max_abs_diff(const JointPositions& a, const JointPositions& b) {
  double m = 0;
  for (size_t i = 0; i < a.xyz.size() && i < b.xyz.size(); ++i) m = std::max(m, double(std::abs(a.xyz[i] - b.xyz[i])));
  return m;
}

// A synthetic 22-joint body built from the SMPL rest directions, walking along an arc that
// turns by `turn` radians in total; the body faces its walking direction.
JointPositions synthetic_turn(int frames, double turn, double speed = 1.2, double fps = 20);

}  // namespace maskctl::test
