#pragma once
// Outputs are written whole or not at all: bytes go to a temporary file in the target's folder,
// are flushed to disk, and the file is renamed over the target. A crash leaves either the old
// file or the new one, never a torn one.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace maskctl {

// Calls write(stream) on a temporary file next to `path`, then fsyncs and renames it.
// Throws maskctl::Error naming the path when any step fails; the temporary is removed.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

void write_text_atomically(const std::filesystem::path& path, const std::string& text);

std::string read_text_file(const std::filesystem::path& path);

}  // namespace maskctl
