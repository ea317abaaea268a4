#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "maskctl/core/json_text.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/goals/objectives.hpp"

namespace maskctl::cli {

void add_goals(CLI::App& app, Globals& g) {
  auto* s = app.add_subcommand("goals", "goal specs: evaluate a motion against them");
  s->require_subcommand(1);
  struct Opts {
    std::string goals, motion;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* e = s->add_subcommand("eval", "evaluate every objective of a goal spec on a joints file [T,22,3]");
  e->add_option("--goals", o->goals, "goal spec YAML")->required();
  e->add_option("--motion", o->motion, "joints .npy [T,22,3], or a .bvh (retargeted by the map its joint names pick, at 20 fps)")->required();
  e->add_flag("--json", o->json, "JSON output");
  e->callback([o, &g] {
    JointPositions j = read_motion_input(o->motion);
    if (j.frames < 2) throw maskctl::Error({o->motion}, "1 frame: goals are evaluated on motions of at least 2 frames");
    auto compiled = goals::compile_goals(o->goals, j.frames, g.threads);
    torch::Tensor t = features::joints_to_tensor(j).unsqueeze(0);
    auto ev = compiled.evaluate(t);
    nlohmann::json out = nlohmann::json::array();
    bool all = true;
    for (const auto& r : ev) {
      bool pass = r.pass[0].item<bool>();
      all = all && pass;
      out.push_back({{"name", r.name}, {"type", r.type}, {"error_m", r.error[0].item<double>()}, {"worst_m", r.worst[0].item<double>()}, {"tolerance_m", r.tolerance},
                     {"pass", pass}, {"outside_grid", r.outside_grid}});
    }
    if (o->json) {
      std::cout << json_text(nlohmann::json{{"goals", out}, {"all_pass", all}, {"frames", j.frames}}) << "\n";
    } else {
      std::cout << std::left << std::setw(28) << "goal" << std::setw(16) << "type" << std::setw(12) << "error (m)" << std::setw(12) << "worst (m)" << std::setw(10) << "tol" << "result\n";
      for (const auto& r : out)
        std::cout << std::setw(28) << r["name"].get<std::string>() << std::setw(16) << r["type"].get<std::string>() << std::setw(12)
                  << std::setprecision(4) << r["error_m"].get<double>() << std::setw(12) << r["worst_m"].get<double>() << std::setw(10)
                  << r["tolerance_m"].get<double>()
                  << (r["pass"].get<bool>() ? "pass" : "FAIL") << "\n";
      std::cout << (all ? "all goals met\n" : "some goals not met\n");
    }
  });
}

}  // namespace maskctl::cli
