#include "maskctl/core/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "maskctl/core/error.hpp"

namespace maskctl {
namespace fs = std::filesystem;

namespace {
void fsync_path(const fs::path& p, bool directory) {
  int fd = ::open(p.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return;  // best effort for directories on odd filesystems
  ::fsync(fd);
  ::close(fd);
}
}  // namespace

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  static std::atomic<unsigned> counter{0};
  if (!path.has_filename()) throw Error({path.string()}, "output path names no file (a folder or nothing given)");
  fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::exists(dir)) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error({path.string()}, "cannot create folder " + dir.string() + ": " + ec.message());
  }
  // Appended, not `"." + string&&`: gcc 12 inlines that into a false -Wrestrict (its bug 105329).
  std::string name = ".";
  name += path.filename().string();
  for (unsigned part : {static_cast<unsigned>(::getpid()), counter++}) {
    name += '.';
    name += std::to_string(part);
  }
  name += ".tmp";
  fs::path tmp = dir / name;
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw Error({path.string()}, std::string("cannot open for writing: ") + std::strerror(errno));
      write(out);
      out.flush();
      if (!out) throw Error({path.string()}, "write failed (disk full?)");
    }
    fsync_path(tmp, false);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw Error({path.string()}, "cannot rename temporary file into place: " + ec.message());
    fsync_path(dir, true);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_text_atomically(const fs::path& path, const std::string& text) {
  write_file_atomically(path, [&](std::ostream& o) { o << text; });
}

std::string read_text_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error({path.string()}, "cannot open file (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace maskctl
