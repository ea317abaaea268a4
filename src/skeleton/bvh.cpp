#include "maskctl/skeleton/bvh.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iomanip>
#include <sstream>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/printed.hpp"

namespace maskctl {

int Skeleton::channel_count() const {
  int n = 0;
  for (const auto& j : joints) n += int(j.channels.size());
  return n;
}

int Skeleton::find(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return int(i);
  return -1;
}

namespace {

// Keywords are matched without case, as Blender's importer matches them: some exporters write
// "End site" or "hierarchy".
bool same_word(const std::string& a, const char* b) {
  size_t i = 0;
  for (; i < a.size() && b[i]; ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return i == a.size() && !b[i];
}

// Beyond this a number is taken as corrupt rather than as a unit: ten kilometres in millimetres,
// or a spin of more than 27,000 turns in degrees. Larger values turn into inf and NaN in the
// single-precision joints.
constexpr double kLargestBvhValue = 1e7;

struct Token {
  std::string text;
  int line;
};

class Lexer {
 public:
  // A UTF-8 byte-order mark, which Windows tools write, is skipped.
  Lexer(const std::string& text, std::string name) : s_(text), name_(std::move(name)) {
    if (s_.compare(0, 3, "\xEF\xBB\xBF") == 0) p_ = 3;
  }

  bool eof() {
    skip();
    return p_ >= s_.size();
  }
  Token next(const char* expected) {
    skip();
    if (p_ >= s_.size()) throw Error({name_, line_}, std::string("unexpected end of file, expected ") + expected);
    size_t b = p_;
    if (s_[p_] == '{' || s_[p_] == '}') {
      ++p_;
    } else {
      while (p_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[p_])) && s_[p_] != '{' &&
             s_[p_] != '}')
        ++p_;
    }
    return {s_.substr(b, p_ - b), line_};
  }
  // A joint name: the rest of the line up to a '{', trimmed, so names with spaces (3ds Max's
  // "Bip01 Pelvis") read whole.
  Token name(const char* expected) {
    Token first = next(expected);
    if (first.text == "{" || first.text == "}") return first;
    size_t e = p_;
    while (e < s_.size() && s_[e] != '\n' && s_[e] != '\r' && s_[e] != '{' && s_[e] != '}') ++e;
    size_t end = e;
    while (end > p_ && std::isspace(static_cast<unsigned char>(s_[end - 1]))) --end;
    first.text += s_.substr(p_, end - p_);
    p_ = end;
    return first;
  }
  // "Frames:" and "Time:" as exporters write them: "Frames: 10", "Frames:10", "Frames : 10".
  void expect_label(const char* word, const char* expected) {
    skip();
    const size_t n = std::char_traits<char>::length(word);
    if (s_.size() - p_ < n || !same_word(s_.substr(p_, n), word)) fail(next(expected), std::string("expected ") + expected);
    p_ += n;
    while (p_ < s_.size() && (s_[p_] == ' ' || s_[p_] == '\t')) ++p_;
    if (p_ >= s_.size() || s_[p_] != ':') fail(next(expected), std::string("expected ") + expected);
    ++p_;
  }
  void expect(const std::string& word) {
    Token t = next(("'" + word + "'").c_str());
    if (!same_word(t.text, word.c_str())) fail(t, "expected '" + word + "'");
  }
  double number(const char* what) {
    skip();
    int ln = line_;
    if (p_ >= s_.size()) throw Error({name_, line_}, std::string("unexpected end of file, expected ") + what);
    const char* begin = s_.c_str() + p_;
    char* end = nullptr;
    double v = std::strtod(begin, &end);
    if (end == begin) {
      Token t = next(what);
      fail(t, std::string("expected ") + what);
    }
    p_ += size_t(end - begin);
    if (p_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[p_])))
      throw Error({name_, ln}, std::string("malformed number, expected ") + what);
    if (!std::isfinite(v)) throw Error({name_, ln}, std::string("non-finite value, expected ") + what);
    return v;
  }
  // An OFFSET coordinate or a channel value: bounded, unlike a count.
  double value(const char* what) {
    skip();
    const int ln = line_;
    const double v = number(what);
    if (std::abs(v) > kLargestBvhValue) {
      throw Error({name_, ln}, printed(v, "%g") + " is out of range (|value| <= 1e7 expected), expected " + what);
    }
    return v;
  }
  [[noreturn]] void fail(const Token& t, const std::string& msg) const {
    std::string shown = t.text.size() > 40 ? t.text.substr(0, 40) + "..." : t.text;
    throw Error({name_, t.line}, msg + ", found '" + shown + "'");
  }
  size_t remaining() const { return s_.size() - p_; }
  int line() const { return line_; }
  const std::string& name() const { return name_; }

 private:
  void skip() {
    while (p_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[p_]))) {
      if (s_[p_] == '\n') ++line_;
      ++p_;
    }
  }
  const std::string& s_;
  std::string name_;
  size_t p_ = 0;
  int line_ = 1;
};

Channel parse_channel(Lexer& lx, const Token& t) {
  static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
  for (int i = 0; i < 6; ++i)
    if (same_word(t.text, names[i])) return Channel(i);
  lx.fail(t, "expected a channel name (Xposition..Zrotation)");
}

void parse_joint(Lexer& lx, Skeleton& sk, int parent, std::string name, bool end_site,
                 const BvhLimits& lim, int depth) {
  if (depth > 256) throw Error({lx.name(), lx.line()}, "hierarchy nested deeper than 256 levels");
  if (int(sk.joints.size()) >= lim.max_joints)
    throw Error({lx.name(), lx.line()}, "more than the limit of " + std::to_string(lim.max_joints) + " joints");
  SkeletonJoint j;
  j.name = std::move(name);
  j.parent = parent;
  j.end_site = end_site;
  int self = int(sk.joints.size());
  sk.joints.push_back(j);
  lx.expect("{");
  bool have_offset = false;
  for (;;) {
    Token t = lx.next("OFFSET, CHANNELS, JOINT, End Site or '}'");
    if (t.text == "}") break;
    if (same_word(t.text, "OFFSET")) {
      for (int c = 0; c < 3; ++c) sk.joints[size_t(self)].offset[size_t(c)] = lx.value("an OFFSET coordinate");
      have_offset = true;
    } else if (same_word(t.text, "CHANNELS")) {
      if (end_site) lx.fail(t, "End Site cannot have CHANNELS");
      if (!sk.joints[size_t(self)].channels.empty()) lx.fail(t, "second CHANNELS line for one joint");
      double n = lx.number("a channel count");
      if (!(n >= 0 && n <= 6 && n == std::floor(n))) {
        throw Error({lx.name(), t.line}, "channel count must be an integer in 0..6, found " + printed(n, "%.10g"));
      }
      for (int c = 0; c < int(n); ++c) {
        Token ct = lx.next("a channel name");
        sk.joints[size_t(self)].channels.push_back(parse_channel(lx, ct));
      }
    } else if (same_word(t.text, "JOINT")) {
      if (end_site) lx.fail(t, "End Site cannot have children");
      Token nm = lx.name("a joint name");
      if (nm.text == "{" || nm.text == "}") lx.fail(nm, "expected a joint name");
      parse_joint(lx, sk, self, nm.text, false, lim, depth + 1);
    } else if (same_word(t.text, "End")) {
      if (end_site) lx.fail(t, "End Site cannot have children");
      lx.expect("Site");
      parse_joint(lx, sk, self, sk.joints[size_t(self)].name + "_end", true, lim, depth + 1);
    } else {
      lx.fail(t, "expected OFFSET, CHANNELS, JOINT, End Site or '}'");
    }
  }
  if (!have_offset) throw Error({lx.name(), lx.line()}, "joint '" + sk.joints[size_t(self)].name + "' has no OFFSET");
}

}  // namespace

BvhClip parse_bvh(const std::string& text, const std::string& name, const BvhLimits& lim) {
  Lexer lx(text, name);
  BvhClip clip;
  clip.source = name;
  lx.expect("HIERARCHY");
  Token t = lx.next("ROOT");
  if (!same_word(t.text, "ROOT")) lx.fail(t, "expected 'ROOT'");
  for (;;) {
    Token nm = lx.name("a root joint name");
    parse_joint(lx, clip.skeleton, -1, nm.text, false, lim, 0);
    Token k = lx.next("'MOTION' or another 'ROOT'");
    if (same_word(k.text, "MOTION")) break;
    if (!same_word(k.text, "ROOT")) lx.fail(k, "expected 'MOTION'");
  }
  lx.expect_label("Frames", "'Frames:'");
  double frames = lx.number("a frame count");
  if (frames < 0 || frames != std::floor(frames)) throw Error({name, lx.line()}, "frame count must be a non-negative integer");
  if (frames > double(lim.max_frames))
    throw Error({name, lx.line()}, "Frames: " + printed(frames, "%.0f") + " exceeds the limit of " + std::to_string(lim.max_frames));
  Token ft = lx.next("'Frame Time:'");
  if (!same_word(ft.text, "Frame")) lx.fail(ft, "expected 'Frame Time:'");
  lx.expect_label("Time", "'Time:'");
  clip.frame_time = lx.number("a frame time in seconds");
  // 1000 fps (a high-speed capture) to 0.1 fps: beyond them a clip is corrupt, not a rate.
  if (!(clip.frame_time >= 0.001) || clip.frame_time > 10) {
    throw Error({name, lx.line()}, "frame time must be in [0.001, 10] seconds, found " + printed(clip.frame_time, "%g"));
  }
  int nch = clip.skeleton.channel_count();
  // Each value takes at least 2 bytes ("0 "): a larger claim than the file can hold is refused
  // before the buffer is allocated.
  double need = frames * double(nch);
  if (need * 2 > double(lx.remaining()) + 2)
    throw Error({name, lx.line()}, "Frames: " + std::to_string((long long)frames) + " x " + std::to_string(nch) +
                                       " channels cannot fit in the rest of the file (truncated?)");
  clip.frames = int(frames);
  clip.values.resize(size_t(need));
  for (size_t i = 0; i < clip.values.size(); ++i) {
    if (lx.eof())
      throw Error({name, lx.line()}, "file ends in frame " + std::to_string(i / size_t(std::max(nch, 1)) + 1) + " of " +
                                         std::to_string(clip.frames) + ": " + std::to_string(nch) +
                                         " channel values per frame expected");
    clip.values[i] = lx.value("a channel value");
  }
  if (!lx.eof()) {
    Token extra = lx.next("end of file");
    lx.fail(extra, "more values than Frames x channels (" + std::to_string(clip.frames) + " x " +
                       std::to_string(nch) + "), expected end of file");
  }
  return clip;
}

BvhClip read_bvh(const std::filesystem::path& path, const BvhLimits& limits) {
  return parse_bvh(read_text_file(path), path.string(), limits);
}

std::string format_bvh(const BvhClip& clip) {
  static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
  const auto& js = clip.skeleton.joints;
  std::ostringstream o;
  o << std::setprecision(9);
  o << "HIERARCHY\n";
  // Children lists, to write the tree recursively.
  std::vector<std::vector<int>> kids(js.size());
  for (size_t i = 0; i < js.size(); ++i)
    if (js[i].parent >= 0) kids[size_t(js[i].parent)].push_back(int(i));
  // Channel values must follow the order joints appear in the file (depth first), which need
  // not be the skeleton's storage order.
  std::vector<int> order;
  std::vector<int> first_channel(js.size(), 0);
  for (size_t i = 1; i < js.size(); ++i) first_channel[i] = first_channel[i - 1] + int(js[i - 1].channels.size());
  std::function<void(int, int)> emit = [&](int j, int depth) {
    order.push_back(j);
    std::string ind(size_t(depth), '\t');
    const auto& J = js[size_t(j)];
    if (J.end_site) o << ind << "End Site\n";
    else o << ind << (J.parent < 0 ? "ROOT " : "JOINT ") << J.name << "\n";
    o << ind << "{\n";
    o << ind << "\tOFFSET " << J.offset[0] << " " << J.offset[1] << " " << J.offset[2] << "\n";
    if (!J.end_site) {
      o << ind << "\tCHANNELS " << J.channels.size();
      for (auto c : J.channels) o << " " << names[int(c)];
      o << "\n";
    }
    for (int k : kids[size_t(j)]) emit(k, depth + 1);
    o << ind << "}\n";
  };
  for (size_t i = 0; i < js.size(); ++i)
    if (js[i].parent < 0) emit(int(i), 0);
  o << "MOTION\nFrames: " << clip.frames << "\nFrame Time: " << clip.frame_time << "\n";
  int nch = clip.skeleton.channel_count();
  o << std::setprecision(7);
  for (int f = 0; f < clip.frames; ++f) {
    const double* v = clip.values.data() + size_t(f) * size_t(nch);
    bool first = true;
    for (int j : order)
      for (size_t c = 0; c < js[size_t(j)].channels.size(); ++c) {
        o << (first ? "" : " ") << v[first_channel[size_t(j)] + int(c)];
        first = false;
      }
    o << "\n";
  }
  return o.str();
}

void write_bvh(const std::filesystem::path& path, const BvhClip& clip) {
  write_text_atomically(path, format_bvh(clip));
}

}  // namespace maskctl
