#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/model/runtime.hpp"
#include "maskctl/skeleton/motion_export.hpp"

namespace maskctl::cli {

std::string default_model_dir() {
  for (const char* p : {"models/default", "../models/default"})
    if (std::filesystem::exists(std::string(p) + "/t2m.ckpt")) return p;
  return "models/default";
}

// `text#length` lines (length in frames, or NA for the model's choice).
static std::vector<model::GenerateRequest> read_prompts(const std::string& path) {
  std::istringstream in(read_text_file(path));
  std::vector<model::GenerateRequest> r;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    auto h = line.rfind('#');
    model::GenerateRequest q;
    q.prompt = line.substr(0, h);
    if (h != std::string::npos) {
      std::string len = line.substr(h + 1);
      if (len != "NA") {
        char* end = nullptr;
        long v = std::strtol(len.c_str(), &end, 10);
        if (len.empty() || *end || v < 4 || v > 196)
          throw Error({path, ln}, "length must be a frame count in 4..196 or NA, found '" + len + "'");
        q.frames = int(v);
      }
    }
    r.push_back(q);
  }
  if (r.empty()) throw Error({path}, "no prompts in file");
  return r;
}

void add_generate(CLI::App& app, Globals& g) {
  struct Opts {
    std::string prompt, prompts, out = "out/motion", model;
    int length = -1, samples = 1;
    double seconds = -1;
    model::GenerateOptions gen;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("generate", "text -> motion: writes OUT.npy [T,22,3], OUT.bvh and OUT.json per sample");
  auto* p1 = c->add_option("--prompt", o->prompt, "text prompt");
  auto* p2 = c->add_option("--prompts", o->prompts, "file with one text#length per line (#NA: the model chooses)");
  p1->excludes(p2);
  c->add_option("--length", o->length, "frames at 20 fps (4..196); default: the model chooses");
  c->add_option("--seconds", o->seconds, "length in seconds (alternative to --length)");
  c->add_option("--seed", o->gen.seed, "random seed")->capture_default_str();
  c->add_option("--num-samples", o->samples, "samples per prompt")->capture_default_str();
  c->add_option("--cfg", o->gen.cfg, "classifier-free guidance scale")->capture_default_str();
  c->add_option("--cfg-residual", o->gen.cfg_residual, "CFG scale of the residual layers")->capture_default_str();
  c->add_option("--temperature", o->gen.temperature, "sampling temperature")->capture_default_str();
  c->add_option("--topk-ratio", o->gen.topk_ratio, "top-k filter ratio (0.9 keeps 10% of codes)")->capture_default_str();
  c->add_option("--steps", o->gen.steps, "MaskGIT unmasking steps")->capture_default_str();
  c->add_option("--out", o->out, "output stem (index appended for several samples)")->capture_default_str();
  c->add_option("--model", o->model, "model folder with tokenizer.ckpt, t2m.ckpt, residual.ckpt");
  c->add_flag("--json", o->json, "print a JSON summary");
  c->callback([o, &g] {
    if (o->prompt.empty() && o->prompts.empty()) throw Error("generate: give --prompt TEXT or --prompts FILE");
    if (o->samples < 1 || o->samples > 1024) throw Error("--num-samples must be in 1..1024");
    std::string info = model::configure_runtime(g.threads);
    if (!g.quiet) std::cerr << info << "\n";
    std::vector<model::GenerateRequest> reqs;
    if (!o->prompts.empty()) reqs = read_prompts(o->prompts);
    else {
      model::GenerateRequest r{o->prompt, o->length};
      if (o->seconds > 0) r.frames = int(std::lround(o->seconds * 20));
      if (r.frames != -1 && (r.frames < 4 || r.frames > 196)) throw Error("length must be 4..196 frames (0.2..9.8 s)");
      reqs.push_back(r);
    }
    std::vector<model::GenerateRequest> all;
    for (const auto& r : reqs)
      for (int s = 0; s < o->samples; ++s) all.push_back(r);
    auto gen = model::Generator::load(o->model.empty() ? default_model_dir() : o->model);
    auto t0 = std::chrono::steady_clock::now();
    auto motions = gen.generate(all, o->gen);
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json summary = nlohmann::json::array();
    for (size_t i = 0; i < motions.size(); ++i) {
      const auto& m = motions[i];
      for (const auto& w : m.unknown_words) std::cerr << "maskctl: warning: unknown word '" << w << "' in prompt '" << m.prompt << "' (ignored)\n";
      std::string stem = all.size() == 1 ? o->out : o->out + "_" + std::to_string(i);
      auto paths = export_motion(stem, m.joints, {{"prompt", m.prompt}, {"seed", o->gen.seed}, {"tokens", m.tokens}, {"cfg", o->gen.cfg}});
      summary.push_back({{"prompt", m.prompt}, {"frames", m.joints.frames}, {"npy", paths.npy.string()}, {"bvh", paths.bvh.string()}});
      if (!g.quiet && !o->json) std::cout << paths.npy.string() << ": '" << m.prompt << "', " << m.joints.frames << " frames\n";
    }
    if (o->json) std::cout << nlohmann::json{{"samples", summary}, {"seconds", secs}}.dump(2) << "\n";
    else if (!g.quiet) std::cout << "generated " << motions.size() << " motion(s) in " << secs << " s\n";
  });
}

}  // namespace maskctl::cli
