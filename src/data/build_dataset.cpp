#include "maskctl/data/build_dataset.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/core/stable_hash.hpp"
#include "maskctl/core/json_text.hpp"
#include "maskctl/data/captions.hpp"
#include "maskctl/data/humanml3d_source.hpp"
#include "maskctl/features/humanml3d.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::data {
namespace fs = std::filesystem;

Split split_of_take(const std::string& take, double val_fraction, double test_fraction) {
  double u = double(fnv1a64(take) % 1000003ull) / 1000003.0;
  if (u < test_fraction) return Split::kTest;
  if (u < test_fraction + val_fraction) return Split::kVal;
  return Split::kTrain;
}

void feature_stats(const std::vector<Clip>& clips, Split split, std::vector<float>& mean, std::vector<float>& sd) {
  const int D = features::kDim;
  std::vector<double> s(D, 0), s2(D, 0);
  double n = 0;
  for (const auto& c : clips) {
    if (c.split != split) continue;
    for (size_t r = 0; r + 1 < size_t(c.frames); ++r) {
      const float* f = c.features.data() + r * D;
      for (int d = 0; d < D; ++d) s[size_t(d)] += f[d], s2[size_t(d)] += double(f[d]) * f[d];
      n += 1;
    }
  }
  if (n < 2) throw Error("feature statistics: the " + std::string(split_name(split)) + " split has fewer than 2 frames");
  mean.assign(D, 0.f);
  std::vector<double> var(D);
  for (int d = 0; d < D; ++d) {
    double m = s[size_t(d)] / n;
    mean[size_t(d)] = float(m);
    var[size_t(d)] = std::max(0.0, s2[size_t(d)] / n - m * m);
  }
  sd.assign(D, 0.f);
  const int groups[][2] = {{0, 1}, {1, 3}, {3, 4}, {4, 67}, {67, 193}, {193, 259}, {259, 263}};
  for (auto g : groups) {
    double m = 0;
    for (int d = g[0]; d < g[1]; ++d) m += std::sqrt(var[size_t(d)]);
    m /= (g[1] - g[0]);
    for (int d = g[0]; d < g[1]; ++d) sd[size_t(d)] = float(std::max(m, 1e-4));
  }
}

namespace {

struct Label {
  std::string content, style;
};

// dataset-N_{content}_{style}_{id}.bvh
bool parse_label(const std::string& stem, Label& l) {
  std::vector<std::string> parts;
  std::stringstream ss(stem);
  std::string p;
  while (std::getline(ss, p, '_')) parts.push_back(p);
  if (parts.size() < 4) return false;
  l.content = parts[1];
  l.style = parts[2];
  return true;
}

Clip make_clip(const std::string& name, Split split, bool mirrored, std::vector<std::string> captions,
               const JointPositions& canonical) {
  Clip c;
  c.name = name;
  c.split = split;
  c.mirrored = mirrored;
  c.captions = std::move(captions);
  c.frames = canonical.frames;
  c.features = features::from_joints(canonical);
  c.joints = canonical.xyz;
  return c;
}

std::vector<Clip> from_bvh_tree(const fs::path& dir, const BuildOptions& opt, BuildReport& rep) {
  if (!fs::is_directory(dir)) throw Error({dir.string()}, "source folder does not exist");
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".bvh") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  rep.files_seen = int(files.size());
  if (files.empty()) throw Error({dir.string()}, "no .bvh files found under the source folder");
  PhraseTable table = read_phrase_table(opt.phrases);
  // Without a map, each file gets the built-in map its joint names pick (a folder may mix rigs).
  const std::optional<RetargetMap> given = opt.retarget_map.empty() ? std::nullopt : std::optional(read_retarget_map(opt.retarget_map));
  std::vector<std::vector<Clip>> per_file(files.size());
  std::vector<std::string> why(files.size());
  std::vector<long long> frames(files.size(), 0);
  std::atomic<size_t> next{0};
  Progress bar("data build", int64_t(files.size()), opt.progress);
  auto work = [&] {
    for (size_t i; (i = next++) < files.size();) {
      const fs::path& f = files[i];
      std::string stem = f.stem().string();
      try {
        Label lab;
        if (!parse_label(stem, lab)) throw Error("file name is not dataset-N_content_style_id");
        JointPositions j = given ? bvh_file_to_smpl22(f, *given, kMotionFps) : bvh_file_to_smpl22(f, kMotionFps);
        if (j.frames < opt.min_frames)
          throw Error(std::to_string(j.frames) + " frames at 20 fps, fewer than the minimum " + std::to_string(opt.min_frames));
        Split sp = split_of_take(stem, opt.val_fraction, opt.test_fraction);
        auto caps = make_captions(table, lab.content, lab.style, opt.captions_per_clip, fnv1a64(stem));
        per_file[i].push_back(make_clip(stem, sp, false, caps, features::canonicalize(j)));
        if (opt.mirror) {
          std::vector<std::string> mc;
          mc.reserve(caps.size());
          for (const auto& c : caps) mc.push_back(swap_left_right(c));
          per_file[i].push_back(make_clip(stem + "#mirror", sp, true, mc, features::canonicalize(features::mirror(j))));
        }
        frames[i] = j.frames;
      } catch (const std::exception& e) {
        why[i] = e.what();
      }
      bar.advance();
    }
  };
  int nt = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  pool.reserve(size_t(nt));
  for (int t = 0; t < nt; ++t) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  bar.finish();
  std::vector<Clip> clips;
  for (size_t i = 0; i < files.size(); ++i) {
    if (!why[i].empty()) {
      rep.skipped.emplace_back(files[i].string(), why[i]);
      continue;
    }
    rep.clips += 1;
    rep.frames += frames[i];
    rep.split_clips[int(per_file[i][0].split)] += 1;
    for (auto& c : per_file[i]) clips.push_back(std::move(c));
  }
  return clips;
}

}  // namespace

std::string BuildReport::to_text() const {
  std::ostringstream o;
  o << "files seen:        " << files_seen << "\n"
    << "clips kept:        " << clips << " (" << clips_written << " written with mirrored copies)\n"
    << "frames (20 fps):   " << frames << "\n";
  o.precision(3);
  o << "hours:             " << hours << "\n"
    << "split (takes):     train " << split_clips[0] << ", val " << split_clips[1] << ", test " << split_clips[2] << "\n"
    << "caption vocabulary: " << vocabulary << " words\n"
    << "skipped:           " << skipped.size() << "\n";
  for (size_t i = 0; i < skipped.size() && i < 20; ++i)
    o << "  " << std::filesystem::path(skipped[i].first).filename().string() << ": " << skipped[i].second << "\n";
  if (skipped.size() > 20) o << "  ... and " << skipped.size() - 20 << " more (meta.json lists all)\n";
  o << "time:              " << format_duration(seconds) << "\n";
  return o.str();
}

BuildReport build_dataset(const BuildOptions& opt) {
  auto t0 = std::chrono::steady_clock::now();
  BuildReport rep;
  auto colon = opt.source.find(':');
  if (colon == std::string::npos)
    throw Error("--source must be bvh:DIR or humanml3d:DIR, found '" + opt.source + "'");
  std::string kind = opt.source.substr(0, colon);
  fs::path dir = opt.source.substr(colon + 1);
  std::vector<Clip> clips;
  std::vector<float> mean, sd;
  if (kind == "bvh") {
    clips = from_bvh_tree(dir, opt, rep);
    feature_stats(clips, Split::kTrain, mean, sd);
  } else if (kind == "humanml3d") {
    clips = read_humanml3d_tree(dir, rep.skipped, &mean, &sd);
    rep.files_seen = int(clips.size() + rep.skipped.size());
    for (const auto& c : clips) {
      rep.clips += 1;
      rep.frames += c.frames;
      rep.split_clips[int(c.split)] += 1;
    }
    if (mean.empty()) feature_stats(clips, Split::kTrain, mean, sd);
  } else {
    throw Error("--source kind must be 'bvh' or 'humanml3d', found '" + kind + "'");
  }
  if (clips.empty()) throw Error({dir.string()}, "no usable clips in the source");
  std::set<std::string> vocab;
  for (const auto& c : clips)
    if (c.split == Split::kTrain)
      for (const auto& s : c.captions)
        for (const auto& w : tokenize_words(s)) vocab.insert(w);
  rep.clips_written = int(clips.size());
  rep.vocabulary = int(vocab.size());
  rep.hours = double(rep.frames) / kMotionFps / 3600.0;
  fs::create_directories(opt.out);
  // meta.json is written last and marks a complete dataset: remove the old one first, so a build
  // killed halfway through a rebuild never looks complete.
  std::filesystem::remove(opt.out / "meta.json");
  write_dataset(opt.out / "dataset.bin", clips);
  write_npy(opt.out / "mean.npy", {features::kDim}, mean.data());
  write_npy(opt.out / "std.npy", {features::kDim}, sd.data());
  std::string vt;
  for (const auto& w : vocab) vt += w + "\n";
  write_text_atomically(opt.out / "vocab.txt", vt);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json meta = {{"format_version", kDatasetVersion},
                         {"source", opt.source},
                         {"fps", 20},
                         {"files_seen", rep.files_seen},
                         {"clips", rep.clips},
                         {"clips_written", rep.clips_written},
                         {"frames", rep.frames},
                         {"hours", rep.hours},
                         {"vocabulary", rep.vocabulary},
                         {"split_takes", {{"train", rep.split_clips[0]}, {"val", rep.split_clips[1]}, {"test", rep.split_clips[2]}}},
                         {"mirrored", opt.mirror},
                         {"seconds", rep.seconds}};
  nlohmann::json sk = nlohmann::json::array();
  for (const auto& [f, w] : rep.skipped) sk.push_back({{"file", f}, {"reason", w}});
  meta["skipped"] = sk;
  write_text_atomically(opt.out / "meta.json", json_text(meta) + "\n");
  return rep;
}

}  // namespace maskctl::data
