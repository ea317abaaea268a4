#include <iostream>

#include "commands.hpp"
#include "maskctl/skeleton/motion_export.hpp"

namespace maskctl::cli {

void add_export(CLI::App& app, Globals& g) {
  struct Opts {
    std::string motion, out;
    float fps = kMotionFps;
    bool raw = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("export", "joints .npy [T,22,3] -> STEM.npy and STEM.bvh of one fixed-skeleton fit (SMPL-like, cm) and STEM.json");
  c->add_option("--motion", o->motion, "joints .npy [T,22,3]")->required();
  c->add_option("--out", o->out, "output stem (STEM.npy, STEM.bvh, STEM.json)")->required();
  c->add_option("--fps", o->fps, "frame rate of the motion")->capture_default_str()->check(frame_rate());
  c->add_flag("--raw-joints", o->raw, "keep the joints as they are (no skeleton fit); the BVH then differs where bones change length");
  c->callback([o, &g] {
    JointPositions j = read_joints_npy(o->motion, o->fps);
    warn_if_implausible(o->motion, j);
    if (o->raw) {
      auto p = export_motion(o->out, j);
      if (!g.quiet) std::cout << "wrote " << p.npy.string() << ", " << p.bvh.string() << ", " << p.json.string() << " (raw joints)\n";
      return;
    }
    SkeletonFitOptions fo;
    fo.threads = g.threads;
    const SkeletonFitResult fit = fit_skeleton(j, fo);
    auto p = export_motion(o->out, fit.joints, {}, &fit);
    if (!g.quiet)
      std::cout << "wrote " << p.npy.string() << ", " << p.bvh.string() << ", " << p.json.string() << " (fixed skeleton; fit residual mean "
                << fit.mean_residual_m * 100 << " cm, max " << fit.max_residual_m * 100 << " cm)\n";
  });
}

}  // namespace maskctl::cli
