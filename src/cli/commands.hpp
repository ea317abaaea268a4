#pragma once
// Each CLI subcommand registers itself on the app; the library does the work.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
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

// A finite number above `lo` (or at least it, when `lo_inclusive`) and at most `hi`: CLI11's
// PositiveNumber and Range let NaN through. `expected` names it in the error.
inline CLI::Validator finite_number(double lo, bool lo_inclusive, double hi, const std::string& expected, const std::string& name) {
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        const bool above = lo_inclusive ? v >= lo : v > lo;
        if (end == s.c_str() || *end != '\0' || !std::isfinite(v) || !above || v > hi) return expected + " expected, found '" + s + "'";
        return "";
      },
      name);
}
inline CLI::Validator positive_finite() { return finite_number(0, false, HUGE_VAL, "a finite number above 0", "POSITIVE"); }
inline CLI::Validator nonnegative_finite() { return finite_number(0, true, HUGE_VAL, "a finite number of at least 0", "NONNEGATIVE"); }
// A frame rate: finite, above 0 and at most 1000 (a 1e9 fps resample asks for a vector past max_size).
inline CLI::Validator frame_rate() { return finite_number(0, false, 1000, "a frame rate in (0, 1000]", "FPS"); }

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
