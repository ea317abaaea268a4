#pragma once
// JSON as the text maskctl writes: two-space indent. A string that is not UTF-8 (a goal name
// from a Latin-1 file) gets U+FFFD for its bad bytes instead of nlohmann's exception halfway
// through a report.
#include <nlohmann/json.hpp>
#include <string>

namespace maskctl {

inline std::string json_text(const nlohmann::json& j) { return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace); }

}  // namespace maskctl
