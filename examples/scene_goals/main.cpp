// Loads a goal spec (its scene mesh, prompt and length with it), compiles it against the baked
// scene, generates one motion under it with the shipped weights, prints the report and writes
// the joints.
//   scene_goals [SPEC.yaml [OUT.npy [SEED]]]   (default: the shipped room)
#include <exception>
#include <iostream>
#include <memory>
#include <string>

#include "maskctl/control/goal_generation.hpp"
#include "maskctl/goals/objectives.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/model/runtime.hpp"
#include "maskctl/skeleton/motion_export.hpp"

int main(int argc, char** argv) {
  namespace mc = maskctl;
  const std::string data = MASKCTL_DATA_DIR;
  const std::string spec = argc > 1 ? argv[1] : data + "/objectives/room.yaml";
  const std::string out = argc > 2 ? argv[2] : "scene_goals.npy";
  try {
    mc::model::configure_runtime(0);  // all cores
    // Offline: the spec's scene is validated and baked (SDF, height maps), the goals bound to it.
    auto goals = std::make_shared<mc::goals::CompiledGoals>(mc::goals::compile_goals(spec));
    auto generator = mc::model::Generator::load(data + "/models/default");

    mc::model::GenerateOptions options;
    options.seed = argc > 3 ? std::stoull(argv[3]) : 1;
    mc::control::ObjectiveRequest request;  // default body priors and route weight
    request.goals = goals;
    const std::vector<mc::model::GenerateRequest> prompts{{goals->spec().prompt, goals->spec().length}};
    auto run = mc::control::generate_under_goals(generator, prompts, options, mc::control::ControlSchedule::fast(), request);

    const auto& motion = run.controlled[0];
    if (!run.plans.empty() && !run.plans[0].found) std::cout << "no route: " << run.plans[0].why << "\n";
    else if (!run.plans.empty()) std::cout << "planned route: " << run.plans[0].length << " m\n";
    std::cout << "'" << motion.motion.prompt << "', " << motion.motion.joints.frames << " frames: " << motion.report.one_line() << "\n";
    mc::write_joints_npy(out, motion.motion.joints);
    std::cout << "wrote " << out << "\n";
    return motion.report.all_met ? 0 : 3;
  } catch (const std::exception& e) {
    std::cerr << "scene_goals: " << e.what() << "\n";
    return 1;
  }
}
