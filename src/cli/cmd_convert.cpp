#include <iostream>

#include "commands.hpp"
#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/retarget.hpp"
#include "maskctl/skeleton/motion_export.hpp"

namespace maskctl::cli {

void add_convert(CLI::App& app, Globals& g) {
  struct Opts {
    std::string in, out, map;
    float fps = kMotionFps;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("convert", "BVH mocap -> global joint positions [T,22,3] (.npy, metres, Y up, 20 fps)");
  c->add_option("input", o->in, "input .bvh file")->required();
  c->add_option("--out", o->out, "output .npy file")->required();
  c->add_option("--map", o->map, "retarget map YAML (default: built-in, chosen by joint names: maskctl's SMPL-22 export or Bandai Namco)");
  c->add_option("--fps", o->fps, "output frame rate")->capture_default_str();
  c->callback([o, &g] {
    BvhClip clip = read_bvh(o->in);
    RetargetMap map = o->map.empty() ? builtin_map_for(clip.skeleton) : read_retarget_map(o->map);
    JointPositions j = bvh_to_smpl22(clip, map, o->fps);
    write_joints_npy(o->out, j);
    if (!g.quiet)
      std::cout << o->in << " -> " << o->out << ": " << j.frames << " frames at " << o->fps << " fps, 22 joints\n";
  });
}

}  // namespace maskctl::cli
