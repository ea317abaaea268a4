#include "maskctl/data/captions.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <set>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/stable_hash.hpp"
#include "maskctl/core/yaml_util.hpp"

namespace maskctl::data {

namespace {
std::vector<std::string> strings(const std::string& file, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence()) throw Error(yaml::where(file, n, key), "expected a list of strings for '" + key + "'");
  std::vector<std::string> v;
  for (const auto& s : n) v.push_back(yaml::string(file, s, key));
  return v;
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
}

std::string tidy(std::string s) {
  std::string out;
  for (char c : s)
    if (!(c == ' ' && (out.empty() || out.back() == ' '))) out += c;
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}
}  // namespace

PhraseTable parse_phrase_table(const std::string& text, const std::string& file) {
  YAML::Node root = yaml::load(text, file);
  yaml::check_keys(file, root, {"templates", "subjects", "contents", "styles"}, "phrase table");
  PhraseTable t;
  t.templates = strings(file, yaml::require(file, root, "templates"), "templates");
  t.subjects = strings(file, yaml::require(file, root, "subjects"), "subjects");
  YAML::Node c = yaml::require(file, root, "contents");
  for (auto it = c.begin(); it != c.end(); ++it) t.contents[it->first.as<std::string>()] = strings(file, it->second, it->first.as<std::string>());
  YAML::Node s = yaml::require(file, root, "styles");
  for (auto it = s.begin(); it != s.end(); ++it) {
    std::string k = it->first.as<std::string>();
    yaml::check_keys(file, it->second, {"manner", "adverb", "subject"}, "style " + k);
    StylePhrases p;
    p.manner = strings(file, yaml::require(file, it->second, "manner"), "manner");
    p.adverb = strings(file, yaml::require(file, it->second, "adverb"), "adverb");
    p.subject = strings(file, yaml::require(file, it->second, "subject"), "subject");
    t.styles[k] = p;
  }
  if (t.templates.empty() || t.subjects.empty()) throw Error({file}, "phrase table needs templates and subjects");
  return t;
}

PhraseTable read_phrase_table(const std::filesystem::path& path) {
  return parse_phrase_table(read_text_file(path), path.string());
}

std::vector<std::string> make_captions(const PhraseTable& t, const std::string& content, const std::string& style,
                                       int count, uint64_t seed) {
  auto ci = t.contents.find(content);
  if (ci == t.contents.end()) throw Error("phrase table has no content '" + content + "'");
  auto si = t.styles.find(style);
  if (si == t.styles.end()) throw Error("phrase table has no style '" + style + "'");
  std::set<std::string> seen;
  std::vector<std::string> out;
  uint64_t h = seed;
  auto pick = [&](const std::vector<std::string>& v) -> const std::string& {
    h = fnv1a64(std::to_string(h), h ^ 0x9e3779b97f4a7c15ull);
    return v[size_t(h % v.size())];
  };
  for (int tries = 0; int(out.size()) < count && tries < 64; ++tries) {
    std::string s = pick(t.templates);
    const auto& sp = si->second;
    replace_all(s, "{styled_subject}", pick(sp.subject));
    replace_all(s, "{subject}", pick(t.subjects));
    replace_all(s, "{action}", pick(ci->second));
    replace_all(s, "{manner_adverb}", pick(sp.adverb));
    replace_all(s, "{manner}", pick(sp.manner));
    s = tidy(s);
    if (seen.insert(s).second) out.push_back(s);
  }
  return out;
}

std::string swap_left_right(const std::string& text) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    auto word_at = [&](const char* w) {
      size_t n = std::char_traits<char>::length(w);
      if (text.compare(i, n, w) != 0) return false;
      bool lb = i == 0 || !std::isalpha(static_cast<unsigned char>(text[i - 1]));
      bool rb = i + n >= text.size() || !std::isalpha(static_cast<unsigned char>(text[i + n]));
      return lb && rb;
    };
    if (word_at("left")) out += "right", i += 4;
    else if (word_at("right")) out += "left", i += 5;
    else if (word_at("Left")) out += "Right", i += 4;
    else if (word_at("Right")) out += "Left", i += 5;
    else out += text[i++];
  }
  return out;
}

std::vector<std::string> tokenize_words(const std::string& text) {
  std::vector<std::string> words;
  std::string w;
  for (char c : text) {
    unsigned char u = static_cast<unsigned char>(c);
    // Bytes of a multi-byte UTF-8 letter stay in their word: "läuft" is one unknown word, not
    // "l" and "uft".
    if (std::isalnum(u) || c == '\'' || u >= 0x80) w += char(std::tolower(u));
    else if (!w.empty()) words.push_back(w), w.clear();
  }
  if (!w.empty()) words.push_back(w);
  return words;
}

bool is_utf8(std::string_view s) {
  static const uint32_t smallest[] = {0, 0x80, 0x800, 0x10000};  // below these, an overlong form
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : -1;  // continuation bytes
    if (n < 0 || i + size_t(n) >= s.size() + (n == 0)) return false;
    uint32_t cp = n == 0 ? c : n == 1 ? c & 0x1Fu : n == 2 ? c & 0x0Fu : c & 0x07u;
    for (int k = 1; k <= n; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + size_t(k)]);
      if ((d >> 6) != 0x2) return false;
      cp = (cp << 6) | (d & 0x3Fu);
    }
    if (cp < smallest[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += size_t(n) + 1;
  }
  return true;
}

}  // namespace maskctl::data
