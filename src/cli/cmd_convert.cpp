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
  c->add_option("--map", o->map, "retarget map YAML (default: the built-in map the joint names pick: maskctl's SMPL-22 export, Bandai Namco, Mixamo, CMU, Biovision/MotionBuilder, SMPL; docs/retarget.md)");
  c->add_option("--fps", o->fps, "output frame rate")->capture_default_str()->check(frame_rate());
  c->callback([o, &g] {
    BvhClip clip = read_bvh(o->in);
    RetargetMap map = o->map.empty() ? builtin_map_for(clip.skeleton, o->in) : read_retarget_map(o->map);
    RetargetReport rep;
    JointPositions j = bvh_to_smpl22(clip, map, o->fps, &rep);
    write_joints_npy(o->out, j);
    for (const auto& w : rep.warnings) std::cerr << "maskctl: warning: " << o->in << ": " << w << "\n";
    if (!g.quiet) {
      std::cout << o->in << " -> " << o->out << ": " << j.frames << " frames at " << o->fps << " fps, 22 joints\n"
                << "  map '" << rep.map << "'" << (o->map.empty() ? " (picked by joint names)" : "") << "; " << rep.unit_name
                << (rep.units_detected ? " (detected)" : "") << ", " << rep.up_axis << " up" << (rep.up_detected ? " (detected)" : "")
                << "; hip height " << rep.hip_height_m << " m\n";
      for (const auto& n : rep.notes) std::cout << "  filled: " << n << "\n";
    }
  });
}

}  // namespace maskctl::cli
