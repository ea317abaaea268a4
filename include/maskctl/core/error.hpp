#pragma once
// One exception type for every user-facing failure: it carries where (file, line, column or
// key) and what was expected, so the CLI can print it verbatim and exit non-zero.
#include <stdexcept>
#include <string>

namespace maskctl {

struct Where {
  std::string file;  // path of the offending input ("" when none)
  int line = 0;      // 1-based; 0 = unknown
  int column = 0;    // 1-based; 0 = unknown
  std::string key;   // YAML key, JSON field or tensor name ("" when none)
};

class Error : public std::runtime_error {
 public:
  Error(const Where& where, const std::string& message);
  explicit Error(const std::string& message) : Error(Where{}, message) {}
  const Where& where() const { return where_; }
  const std::string& bare_message() const { return bare_; }

 private:
  Where where_;
  std::string bare_;
};

std::string format_where(const Where& w);

}  // namespace maskctl
