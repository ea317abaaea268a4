#include "maskctl/core/error.hpp"

namespace maskctl {

std::string format_where(const Where& w) {
  std::string s = w.file;
  if (w.line > 0) {
    s.append(s.empty() ? "line " : ":");
    s.append(std::to_string(w.line));
    if (w.column > 0) s.append(":").append(std::to_string(w.column));
  }
  if (!w.key.empty()) {
    if (!s.empty()) s.append(": ");
    s.append("key '").append(w.key).append("'");
  }
  return s;
}

static std::string compose(const Where& w, const std::string& message) {
  std::string where = format_where(w);
  if (where.empty()) return message;
  where.append(": ");
  where.append(message);
  return where;
}

Error::Error(const Where& where, const std::string& message)
    : std::runtime_error(compose(where, message)), where_(where), bare_(message) {}

}  // namespace maskctl
