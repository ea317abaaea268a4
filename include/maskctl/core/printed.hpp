#pragma once

#include <cstdio>
#include <string>

namespace maskctl {

// A number as printf shows it, for error and report text: std::to_string has no %g or fixed
// digits, and a count read as a double may be past long long's range, so it cannot be cast first.
// `format` holds one conversion of a double (%g, %.2f, ...).
inline std::string printed(double v, const char* format) {
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

}  // namespace maskctl
