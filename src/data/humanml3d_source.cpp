#include "maskctl/data/humanml3d_source.hpp"

#include <cmath>
#include <sstream>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/features/humanml3d.hpp"
#include "maskctl/features/recover_cpu.hpp"
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::data {
namespace fs = std::filesystem;

std::vector<CaptionLine> parse_caption_lines(const std::string& text, const std::string& name) {
  std::vector<CaptionLine> out;
  std::stringstream ss(text);
  std::string line;
  int ln = 0;
  while (std::getline(ss, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string part;
    while (std::getline(ls, part, '#')) f.push_back(part);
    if (f.size() != 4)
      throw Error({name, ln}, "caption line needs 4 fields caption#tokens#start#end, found " + std::to_string(f.size()));
    CaptionLine c;
    c.caption = f[0];
    if (c.caption.empty()) throw Error({name, ln}, "empty caption");
    auto num = [&](const std::string& s, const char* what) {
      char* end = nullptr;
      double v = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0' || !std::isfinite(v) || v < 0)
        throw Error({name, ln}, std::string(what) + " must be a non-negative number of seconds, found '" + s + "'");
      return v;
    };
    c.start = num(f[2], "start");
    c.end = num(f[3], "end");
    if (c.end != 0 && c.end <= c.start) throw Error({name, ln}, "end must be after start");
    out.push_back(c);
  }
  return out;
}

std::vector<std::string> parse_split_file(const std::string& text, const std::string& name) {
  std::vector<std::string> ids;
  std::stringstream ss(text);
  std::string line;
  int ln = 0;
  while (std::getline(ss, line)) {
    ++ln;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    if (line.empty()) continue;
    if (line.find('/') != std::string::npos || line.find("..") != std::string::npos || line.find('\0') != std::string::npos)
      throw Error({name, ln}, "clip id must be a plain file stem, found '" + line + "'");
    ids.push_back(line);
  }
  return ids;
}

std::vector<Clip> read_humanml3d_tree(const fs::path& dir, std::vector<std::pair<std::string, std::string>>& skipped,
                                      std::vector<float>* mean, std::vector<float>* sd) {
  if (!fs::is_directory(dir / "new_joint_vecs"))
    throw Error({(dir / "new_joint_vecs").string()}, "HumanML3D tree expected: folder new_joint_vecs/ is missing");
  std::vector<Clip> clips;
  const std::pair<const char*, Split> splits[] = {{"train", Split::kTrain}, {"val", Split::kVal}, {"test", Split::kTest}};
  for (const auto& [fname, split] : splits) {
    const Split sp = split;  // a plain variable: clang 14 cannot capture structured bindings
    fs::path sf = dir / (std::string(fname) + ".txt");
    if (!fs::exists(sf)) throw Error({sf.string()}, "split file is missing");
    for (const auto& id : parse_split_file(read_text_file(sf), sf.string())) {
      fs::path vec = dir / "new_joint_vecs" / (id + ".npy"), txt = dir / "texts" / (id + ".txt");
      try {
        NpyArray a = read_npy(vec);
        if (a.shape.size() != 2 || a.shape[1] != features::kDim || a.shape[0] < 2)
          throw Error({vec.string()}, "features [T,263] with T >= 2 expected");
        auto caps = parse_caption_lines(read_text_file(txt), txt.string());
        int rows = int(a.shape[0]);
        std::vector<std::string> whole;
        std::vector<CaptionLine> parts;
        for (const auto& c : caps) (c.start == 0 && c.end == 0 ? (void)whole.push_back(c.caption) : parts.push_back(c));
        auto add = [&](const std::string& name, int r0, int r1, std::vector<std::string> cs) {
          Clip c;
          c.name = name;
          c.split = sp;
          c.captions = std::move(cs);
          int n = r1 - r0;
          c.features.assign(a.data.begin() + int64_t(r0) * features::kDim, a.data.begin() + int64_t(r1) * features::kDim);
          // Joints from R; the frame after the last row (features hold T-1 rows) repeats the last.
          JointPositions j = features::recover_joints_cpu(c.features.data(), n);
          c.frames = n + 1;
          c.joints = j.xyz;
          for (int k = 0; k < 22; ++k)
            for (int d = 0; d < 3; ++d) c.joints.push_back(j.at(n - 1, k)[d]);
          clips.push_back(std::move(c));
        };
        if (!whole.empty()) add(id, 0, rows, whole);
        int k = 0;
        for (const auto& p : parts) {
          int r0 = int(std::floor(p.start * kMotionFps)), r1 = std::min(rows, int(std::floor(p.end * kMotionFps)));
          if (r1 - r0 >= 2) add(id + "#" + std::to_string(k++), r0, r1, {p.caption});
        }
      } catch (const std::exception& e) {
        skipped.emplace_back(vec.string(), e.what());
      }
    }
  }
  if (mean && sd && fs::exists(dir / "Mean.npy") && fs::exists(dir / "Std.npy")) {
    NpyArray m = read_npy(dir / "Mean.npy"), s = read_npy(dir / "Std.npy");
    if (m.size() != features::kDim || s.size() != features::kDim)
      throw Error({(dir / "Mean.npy").string()}, "Mean/Std of 263 values expected");
    *mean = m.data;
    *sd = s.data;
  }
  return clips;
}

}  // namespace maskctl::data
