#pragma once
#include <filesystem>
#include <string>

#include "maskctl/skeleton/skeleton.hpp"

namespace maskctl {

// Documented limits on counts read from a file (checked before anything is allocated).
struct BvhLimits {
  int max_joints = 1024;
  long long max_frames = 10'000'000;
};

// Parses BVH text. `name` appears in error messages (file:line: what was expected).
BvhClip parse_bvh(const std::string& text, const std::string& name, const BvhLimits& limits = {});
BvhClip read_bvh(const std::filesystem::path& path, const BvhLimits& limits = {});

std::string format_bvh(const BvhClip& clip);
void write_bvh(const std::filesystem::path& path, const BvhClip& clip);

}  // namespace maskctl
