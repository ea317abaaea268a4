#include "body_options.hpp"

namespace maskctl::cli {

void add_body_options(CLI::App* c, control::BodyPriorOptions& body) {
  c->add_option("--body-weight", body.weight, "weight of the body priors against the goals")->capture_default_str();
  c->add_option("--bone-tolerance", body.bone_tolerance, "relative change a bone may have from the unconstrained motion's length")
      ->capture_default_str();
  c->add_flag("--no-self-collision-prior{false}", body.self_collision, "let controlled limbs sink deeper into each other than the unconstrained motion's");
  c->add_flag("--no-rigidity-prior{false}", body.rigidity,
              "let controlled joints stray further from a rigid body than the unconstrained motion's (what the skeleton fit can follow)");
  c->add_flag("--no-skating-prior{false}", body.skating, "let controlled feet skate more than the unconstrained motion's");
  c->add_flag("--no-skating-allowance{false}", body.skating_allowance,
              "the skating prior makes every skating step pay, not only skating beyond the unconstrained motion's at the same step");
  c->add_option("--skating-weight", body.skating_weight, "weight of the skating prior, x --body-weight")->capture_default_str();
}

}  // namespace maskctl::cli
