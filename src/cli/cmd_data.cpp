#include <filesystem>
#include <iostream>
#include <vector>

#include "commands.hpp"
#include "maskctl/eval/motion_metrics.hpp"
#include "maskctl/skeleton/self_collision.hpp"
#include "maskctl/skeleton/smpl22.hpp"
#include "maskctl/data/build_dataset.hpp"
#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/data/dataset_file.hpp"

namespace maskctl::cli {

void add_data(CLI::App& app, Globals& g) {
  auto* d = app.add_subcommand("data", "dataset tools");
  d->require_subcommand(1);
  auto o = std::make_shared<data::BuildOptions>();
  auto* b = d->add_subcommand("build", "a BVH tree or a HumanML3D tree -> 20 fps features, captions, split, mean/std");
  b->add_option("--source", o->source, "bvh:DIR or humanml3d:DIR")->required();
  b->add_option("--out", o->out, "output folder")->required();
  b->add_option("--phrases", o->phrases, "caption phrasing table (YAML)")->default_str(shipped_path("data/captions/bandai_namco.yaml"));
  b->add_option("--map", o->retarget_map, "retarget map YAML (default: for each file, the built-in map its joint names pick; docs/retarget.md)");
  b->add_option("--captions-per-clip", o->captions_per_clip, "captions generated per clip")->capture_default_str();
  b->add_option("--min-frames", o->min_frames, "skip clips shorter than this (20 fps)")->capture_default_str();
  b->add_flag("!--no-mirror", o->mirror, "do not add mirrored copies");
  auto json = std::make_shared<bool>(false);
  b->add_flag("--json", *json, "print the report as JSON");
  b->callback([o, json, &g] {
    if (o->phrases.empty()) o->phrases = shipped_path("data/captions/bandai_namco.yaml");
    o->threads = g.threads;
    o->progress = !g.quiet;
    auto rep = data::build_dataset(*o);
    if (*json) std::cout << read_text_file(o->out / "meta.json");
    else std::cout << rep.to_text();
  });
  auto dir = std::make_shared<std::filesystem::path>();
  auto* c = d->add_subcommand("check", "verify a built dataset loads whole (checksum, statistics) and print its counts");
  c->add_option("--data", *dir, "built dataset folder")->required();
  c->callback([dir] {
    auto clips = data::read_dataset(*dir / "dataset.bin");
    for (const char* f : {"mean.npy", "std.npy"}) {
      auto a = read_npy(*dir / f);
      if (a.data.size() != 263) throw Error({(*dir / f).string()}, "263 values expected");
    }
    (void)read_text_file(*dir / "meta.json");
    int64_t frames = 0;
    for (const auto& k : clips) frames += k.frames;
    std::cout << "dataset " << dir->string() << ": " << clips.size() << " clips, " << frames << " frames: complete\n";
    // The bound the body prior of controlled generation uses (control/body_prior.hpp).
    auto originals = [&clips](data::Split split) {
      std::vector<JointPositions> out;
      for (const auto& k : clips)
        if (k.split == split && !k.mirrored) {
          JointPositions j = JointPositions::zeros(k.frames, 22);
          j.xyz = k.joints;
          out.push_back(std::move(j));
        }
      return out;
    };
    const std::vector<JointPositions> train = originals(data::Split::kTrain);
    const std::vector<JointPositions> held_out = originals(data::Split::kTest);
    if (!train.empty()) {
      // Each quantile once: every one sorts a pass over the whole train split (12 M entries for the accelerations).
      const double a99 = eval::acceleration_quantile(train, 0.99), a999 = eval::acceleration_quantile(train, 0.999);
      const double s99 = eval::speed_quantile(train, 0.99), s999 = eval::speed_quantile(train, 0.999);
      const double v99 = eval::vertical_speed_quantile(train, smpl22::kPelvis, 0.99);
      const double v999 = eval::vertical_speed_quantile(train, smpl22::kPelvis, 0.999), vmax = eval::vertical_speed_quantile(train, smpl22::kPelvis, 1.0);
      std::cout << "joint acceleration over the train split's originals: 99th percentile " << a99 << ", 99.9th " << a999 << " m/frame^2\n"
                << "joint speed over the train split's originals: 99th percentile " << s99 << ", 99.9th " << s999 << " m/frame\n"
                << "pelvis vertical speed over the train split's originals: 99th percentile " << v99 << ", 99.9th " << v999 << ", max "
                << vmax << " m/frame\n";
      if (!held_out.empty()) {
        // How often the HSI benchmark's plausibility rules (evaluation/hsi_benchmark.hpp) would
        // reject real capture: the rate a generated motion's rejections should be read against.
        int over_a = 0, over_v = 0;
        for (const auto& j : held_out) {
          over_a += eval::max_acceleration(j) > a999 ? 1 : 0;
          over_v += eval::max_vertical_speed(j, smpl22::kPelvis) > v999 ? 1 : 0;
        }
        std::cout << "test clips (originals, " << held_out.size() << ") above the train 99.9th percentile: acceleration "
                  << 100.0 * over_a / double(held_out.size()) << "%, pelvis vertical speed " << 100.0 * over_v / double(held_out.size())
                  << "%\n";
      }
    }
    if (!train.empty()) {
      // The self-collision capsules' calibration (skeleton/self_collision.hpp): real bodies touch,
      // they do not sink into themselves.
      std::vector<double> depth;
      for (const auto& j : train) depth.push_back(skeleton::max_self_penetration(j));
      std::sort(depth.begin(), depth.end());
      auto at = [&](double q) { return depth[std::min(depth.size() - 1, size_t(q * double(depth.size())))]; };
      std::cout << "self-penetration per clip over the train split's originals: median " << at(0.5) << ", 90th percentile " << at(0.9)
                << ", 99th " << at(0.99) << ", max " << depth.back() << " m\n";
    }
  });
}

}  // namespace maskctl::cli
