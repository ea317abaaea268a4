#pragma once
// Each CLI subcommand registers itself on the app; the library does the work.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <string>

#include "maskctl/skeleton/motion.hpp"

namespace maskctl::cli {

// A file shipped with maskctl (models/default, data/captions/...), wherever maskctl runs from.
std::string shipped_path(const std::string& relative);

// A --motion argument: a .npy of joints or a .bvh (skeleton::read_motion_file), the retarget's
// warnings printed as convert prints them.
JointPositions read_motion_input(const std::string& path);
// Prints joints_plausibility_warnings for a user's joints file.
void warn_if_implausible(const std::string& path, const JointPositions& joints);

// A number above 0 that is not infinite or NaN (CLI::PositiveNumber lets NaN through).
inline CLI::Validator positive_finite() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end != '\0' || !std::isfinite(v) || !(v > 0)) return "a finite number above 0 expected, found '" + s + "'";
        return "";
      },
      "POSITIVE");
}

// A frame rate: finite, above 0 and at most 1000 (a 1e9 fps resample asks for a vector past max_size).
inline CLI::Validator frame_rate() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end != '\0' || !std::isfinite(v) || !(v > 0) || v > 1000)
          return "a frame rate in (0, 1000] expected, found '" + s + "'";
        return "";
      },
      "FPS");
}

// An integer of at least `least` (a seed: 0; a length: 1), said plainly (CLI11's ranges print 1.8e308).
inline CLI::Validator integer_at_least(unsigned least) {
  return CLI::Validator(
      [least](std::string& s) -> std::string {
        // Unsigned, so every 64-bit seed passes; strtoull would wrap a minus sign round.
        const auto first = s.find_first_not_of(" \t");
        char* end = nullptr;
        errno = 0;
        const unsigned long long v = first == std::string::npos || s[first] == '-' ? 0 : std::strtoull(s.c_str(), &end, 10);
        if (!end || end == s.c_str() || *end != '\0' || errno == ERANGE || v < static_cast<unsigned long long>(least))
          return "an integer of at least " + std::to_string(least) + " expected, found '" + s + "'";
        return "";
      },
      "INT>=" + std::to_string(least));
}

struct Globals {
  int threads = 0;
  bool quiet = false;
};

void add_convert(CLI::App& app, Globals& g);
void add_data(CLI::App& app, Globals& g);
void add_export(CLI::App& app, Globals& g);
void add_train(CLI::App& app, Globals& g);
void add_generate(CLI::App& app, Globals& g);
void add_eval(CLI::App& app, Globals& g, int argc, char** argv);
#ifdef MASKCTL_HAVE_GEOMETRY
void add_scene(CLI::App& app, Globals& g);
void add_goals(CLI::App& app, Globals& g);
void add_render(CLI::App& app, Globals& g);
#endif

}  // namespace maskctl::cli
