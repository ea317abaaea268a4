#include <iostream>

#include "commands.hpp"
#include "maskctl/skeleton/motion_export.hpp"

namespace maskctl::cli {

void add_export(CLI::App& app, Globals& g) {
  struct Opts {
    std::string motion, out;
    float fps = kMotionFps;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("export", "joints .npy [T,22,3] -> STEM.npy, STEM.bvh (SMPL-like skeleton, cm) and STEM.json");
  c->add_option("--motion", o->motion, "joints .npy [T,22,3]")->required();
  c->add_option("--out", o->out, "output stem (STEM.npy, STEM.bvh, STEM.json)")->required();
  c->add_option("--fps", o->fps, "frame rate of the motion")->capture_default_str();
  c->callback([o, &g] {
    JointPositions j = read_joints_npy(o->motion, o->fps);
    auto p = export_motion(o->out, j);
    if (!g.quiet) std::cout << "wrote " << p.npy.string() << ", " << p.bvh.string() << ", " << p.json.string() << "\n";
  });
}

}  // namespace maskctl::cli
