#pragma once
// The body-prior options, the same on `generate` and `eval hsi`.
#include <CLI/CLI.hpp>

#include "maskctl/control/objectives_for.hpp"

namespace maskctl::cli {

// --body-weight, --bone-tolerance, --no-skating-prior, --skating-weight, --no-self-collision-prior.
void add_body_options(CLI::App* c, control::BodyPriorOptions& body);

}  // namespace maskctl::cli
