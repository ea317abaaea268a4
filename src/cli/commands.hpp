#pragma once
// Each CLI subcommand registers itself on the app; the library does the work.
#include <CLI/CLI.hpp>

#include <string>

namespace maskctl::cli {

// A file shipped with maskctl (models/default, data/captions/...), wherever maskctl runs from.
std::string shipped_path(const std::string& relative);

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
