#include "maskctl/data/dataset_file.hpp"

#include <cstring>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/stable_hash.hpp"
#include "maskctl/features/humanml3d.hpp"

namespace maskctl::data {

const char* split_name(Split s) {
  switch (s) {
    case Split::kTrain: return "train";
    case Split::kVal: return "val";
    case Split::kTest: return "test";
  }
  return "?";
}

Split split_from_name(const std::string& name) {
  for (Split s : {Split::kTrain, Split::kVal, Split::kTest})
    if (name == split_name(s)) return s;
  throw Error("split must be train, val or test, not '" + name + "'");
}

namespace {
constexpr char kMagic[8] = {'M', 'S', 'K', 'C', 'T', 'L', 'D', 'S'};

struct Writer {
  std::string b;
  template <class T> void pod(T v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void str(const std::string& s) { pod(uint32_t(s.size())), b += s; }
  void floats(const std::vector<float>& v) { b.append(reinterpret_cast<const char*>(v.data()), v.size() * 4); }
};

struct Reader {
  const std::string& b;
  std::string name;
  size_t p = 0;
  void need(size_t n, const char* what) {
    if (b.size() - p < n) throw Error({name}, std::string("truncated dataset file while reading ") + what);
  }
  template <class T> T pod(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, b.data() + p, sizeof v);
    p += sizeof v;
    return v;
  }
  std::string str(uint32_t limit, const char* what) {
    uint32_t n = pod<uint32_t>(what);
    if (n > limit) throw Error({name}, std::string(what) + " of " + std::to_string(n) + " bytes exceeds the limit " + std::to_string(limit));
    need(n, what);
    std::string s = b.substr(p, n);
    p += n;
    return s;
  }
  std::vector<float> floats(size_t n, const char* what) {
    if (n > (b.size() - p) / 4) throw Error({name}, std::string("truncated dataset file while reading ") + what);
    std::vector<float> v(n);
    std::memcpy(v.data(), b.data() + p, n * 4);
    p += n * 4;
    return v;
  }
};
}  // namespace

void write_dataset(const std::filesystem::path& path, const std::vector<Clip>& clips) {
  Writer w;
  w.b.append(kMagic, 8);
  w.pod(kDatasetVersion);
  w.pod(uint32_t(features::kDim));
  w.pod(uint32_t(22));
  w.pod(uint64_t(clips.size()));
  for (const auto& c : clips) {
    w.str(c.name);
    w.pod(uint8_t(c.split));
    w.pod(uint8_t(c.mirrored));
    w.pod(uint32_t(c.captions.size()));
    for (const auto& s : c.captions) w.str(s);
    w.pod(uint32_t(c.frames));
    w.floats(c.features);
    w.floats(c.joints);
  }
  w.pod(fnv1a64_bytes(w.b.data(), w.b.size()));
  write_file_atomically(path, [&](std::ostream& o) { o.write(w.b.data(), std::streamsize(w.b.size())); });
}

std::vector<Clip> parse_dataset(const std::string& bytes, const std::string& name, const DatasetLimits& lim) {
  Reader r{bytes, name};
  r.need(8, "magic");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) throw Error({name}, "not a maskctl dataset file (magic MSKCTLDS expected)");
  r.p = 8;
  uint32_t ver = r.pod<uint32_t>("version");
  if (ver != kDatasetVersion)
    throw Error({name}, "dataset version " + std::to_string(ver) + ", this maskctl reads version " + std::to_string(kDatasetVersion) + " (rebuild with maskctl data build)");
  uint32_t dim = r.pod<uint32_t>("feature dim"), nj = r.pod<uint32_t>("joint count");
  if (dim != features::kDim || nj != 22)
    throw Error({name}, "dataset has " + std::to_string(dim) + "-dim features and " + std::to_string(nj) + " joints, 263 and 22 expected");
  if (bytes.size() < 8 + 8) throw Error({name}, "truncated dataset file");
  uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (stored != fnv1a64_bytes(bytes.data(), bytes.size() - 8))
    throw Error({name}, "dataset checksum mismatch: the file is truncated or corrupt");
  uint64_t n = r.pod<uint64_t>("clip count");
  if (n > lim.max_clips) throw Error({name}, "clip count " + std::to_string(n) + " exceeds the limit " + std::to_string(lim.max_clips));
  std::vector<Clip> clips;
  for (uint64_t i = 0; i < n; ++i) {
    Clip c;
    c.name = r.str(lim.max_string, "clip name");
    uint8_t sp = r.pod<uint8_t>("split");
    if (sp > 2) throw Error({name}, "clip '" + c.name + "': split " + std::to_string(sp) + " (0..2 expected)");
    c.split = Split(sp);
    c.mirrored = r.pod<uint8_t>("mirrored flag") != 0;
    uint32_t nc = r.pod<uint32_t>("caption count");
    if (nc > lim.max_captions) throw Error({name}, "clip '" + c.name + "': " + std::to_string(nc) + " captions exceeds the limit");
    for (uint32_t k = 0; k < nc; ++k) c.captions.push_back(r.str(lim.max_string, "caption"));
    uint32_t T = r.pod<uint32_t>("frame count");
    if (T < 2 || T > lim.max_frames)
      throw Error({name}, "clip '" + c.name + "': " + std::to_string(T) + " frames (2.." + std::to_string(lim.max_frames) + " expected)");
    c.frames = int(T);
    c.features = r.floats(size_t(T - 1) * features::kDim, "features");
    c.joints = r.floats(size_t(T) * 66, "joints");
    clips.push_back(std::move(c));
  }
  if (r.p != bytes.size() - 8) throw Error({name}, "trailing bytes after the last clip");
  return clips;
}

std::vector<Clip> read_dataset(const std::filesystem::path& path, const DatasetLimits& lim) {
  return parse_dataset(read_text_file(path), path.string(), lim);
}

}  // namespace maskctl::data
