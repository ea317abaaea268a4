// maskctl: text-to-motion with spatial goals. This file only wires subcommands; see
// docs/architecture.md for the pipeline.
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "maskctl/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"maskctl: generate human motion from text and make it obey spatial goals"};
  app.require_subcommand(1);
  maskctl::cli::Globals g;
  app.add_option("--threads", g.threads, "worker threads (0 = all cores)")->capture_default_str();
  app.add_flag("-q,--quiet", g.quiet, "no progress bars");
  maskctl::cli::add_convert(app, g);
  maskctl::cli::add_data(app, g);
  maskctl::cli::add_export(app, g);
  maskctl::cli::add_train(app, g);
  maskctl::cli::add_generate(app, g);
  maskctl::cli::add_eval(app, g, argc, argv);
#ifdef MASKCTL_HAVE_GEOMETRY
  maskctl::cli::add_scene(app, g);
  maskctl::cli::add_goals(app, g);
  maskctl::cli::add_render(app, g);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const maskctl::Error& e) {
    std::fprintf(stderr, "maskctl: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maskctl: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
