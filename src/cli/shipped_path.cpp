#include <filesystem>
#include <vector>

#include "commands.hpp"

namespace maskctl::cli {

std::string shipped_path(const std::string& relative) {
  // The working folder, its parent, the source tree above the binary (build/maskctl -> ..), an
  // install prefix (bin/maskctl -> share/maskctl), then the source tree the binary was configured
  // from (a build folder outside the tree).
  namespace fs = std::filesystem;
  std::vector<fs::path> tries = {relative, fs::path("..") / relative};
  std::error_code ec;
  auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    tries.push_back(exe.parent_path().parent_path() / relative);
    tries.push_back(exe.parent_path().parent_path() / "share" / "maskctl" / relative);
  }
#ifdef MASKCTL_SOURCE_DIR
  tries.push_back(fs::path(MASKCTL_SOURCE_DIR) / relative);
#endif
  for (const auto& p : tries)
    if (fs::exists(p, ec)) return p.string();
  return relative;
}

}  // namespace maskctl::cli
