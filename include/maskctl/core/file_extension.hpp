#pragma once
// A file's extension in lower case (".OBJ" -> ".obj"): how the readers pick a format, so a file
// named by Windows tools in capitals is read like any other.
#include <cctype>
#include <filesystem>
#include <string>

namespace maskctl {

inline std::string lower_extension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace maskctl
