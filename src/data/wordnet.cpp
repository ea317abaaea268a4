#include "maskctl/data/wordnet.hpp"

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

namespace maskctl::data {

// Named, not anonymous: WordNet::Files (external linkage) holds these types.
namespace wordnet_detail {

constexpr std::array<char, 4> kPos = {'n', 'v', 'a', 'r'};
// A sense tagged less than this share as often as the lemma's most frequent one is not what a
// user means by the word ("sits" as in "sits for a portrait" reads as "shows").
constexpr double kDominantShare = 0.2;
// A part of speech tagged less than this share as often as the word's most frequent one.
constexpr double kMinorPartOfSpeech = 0.1;
// Fewer tags than this (on a lemma's most frequent sense) say nothing about which sense is meant.
constexpr int kMinEvidence = 5;
// lexnames: the lexicographer file of numbers and units.
constexpr int kNounQuantity = 23;
const char* pos_name(char p) { return p == 'n' ? "noun" : p == 'v' ? "verb" : p == 'a' ? "adj" : "adv"; }

// A sorted WordNet text file (index.*, *.exc): binary search on the first field of its lines.
struct SortedLines {
  std::string text;
  std::vector<size_t> starts;  // lines that are not the licence header (which starts with spaces)
  explicit SortedLines(std::string t) : text(std::move(t)) {
    for (size_t i = 0; i < text.size();) {
      const size_t e = text.find('\n', i);
      if (text[i] != ' ') starts.push_back(i);
      i = e == std::string::npos ? text.size() : e + 1;
    }
  }
  std::string_view key(size_t line) const {
    const size_t b = starts[line], e = text.find(' ', b);
    return std::string_view(text).substr(b, (e == std::string::npos ? text.size() : e) - b);
  }
  // The whole line whose first field is `k`, or "".
  std::string find(const std::string& k) const {
    size_t lo = 0, hi = starts.size();
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (key(mid) < k) lo = mid + 1;
      else hi = mid;
    }
    if (lo == starts.size() || key(lo) != k) return "";
    return line(lo);
  }
  // Every line whose first field starts with `prefix`, in order.
  std::vector<std::string> with_prefix(const std::string& prefix) const {
    size_t lo = 0, hi = starts.size();
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (key(mid) < prefix) lo = mid + 1;
      else hi = mid;
    }
    std::vector<std::string> out;
    for (; lo < starts.size() && key(lo).substr(0, prefix.size()) == prefix; ++lo) out.push_back(line(lo));
    return out;
  }
  std::string line(size_t i) const {
    const size_t e = text.find('\n', starts[i]);
    return text.substr(starts[i], (e == std::string::npos ? text.size() : e) - starts[i]);
  }
};

std::vector<std::string> fields(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> out;
  for (std::string f; s >> f;) out.push_back(f);
  return out;
}

struct Synset {
  int lexicographer_file = -1;  // 23: noun.quantity (numbers, units)
  std::vector<std::string> lemmas;
  std::vector<std::pair<std::string, std::pair<long, char>>> pointers;  // symbol, (offset, pos)
};

}  // namespace wordnet_detail
using namespace wordnet_detail;

struct WordNet::Files {
  std::map<char, SortedLines> index, exceptions;
  std::map<char, std::filesystem::path> data;
  // cntlist.rev: how often each sense was tagged in the Brown corpus; empty when the file is absent.
  SortedLines counts{std::string()};

  // The synset offsets of `lemma`'s senses, sense 1 first (WordNet's frequency order).
  std::vector<long> senses(const std::string& lemma, char pos) const {
    // index line: lemma pos synset_cnt p_cnt [ptr_symbol...] sense_cnt tagsense_cnt offsets...
    const std::vector<std::string> v = fields(index.at(pos).find(lemma));
    std::vector<long> offsets;
    if (v.size() < 4) return offsets;
    const int synsets = std::atoi(v[2].c_str()), pointer_kinds = std::atoi(v[3].c_str());
    for (size_t i = 4 + size_t(pointer_kinds) + 2; i < v.size() && int(offsets.size()) < synsets; ++i) offsets.push_back(std::atol(v[i].c_str()));
    return offsets;
  }
  // Tag counts of `lemma`'s senses as a `pos`, by sense number - 1 (0 where untagged).
  std::vector<int> sense_counts(const std::string& lemma, char pos) const {
    // A sense key is lemma%ss_type:...; ss_type 1 noun, 2 verb, 3 adjective, 4 adverb, 5 satellite.
    std::vector<std::string> types = {pos == 'n' ? "1" : pos == 'v' ? "2" : pos == 'a' ? "3" : "4"};
    if (pos == 'a') types.push_back("5");
    std::vector<int> out;
    for (const auto& t : types)
      for (const auto& line : counts.with_prefix(lemma + "%" + t + ":")) {
        const std::vector<std::string> f = fields(line);
        if (f.size() < 3) continue;
        const int sense = std::atoi(f[1].c_str()), n = std::atoi(f[2].c_str());
        if (sense < 1 || sense > 1000) continue;
        if (out.size() < size_t(sense)) out.resize(size_t(sense), 0);
        out[size_t(sense) - 1] += n;
      }
    return out;
  }
  // Whether sense `sense` (1-based) of `lemma` is one a reader would take it in: its first, or
  // one tagged at least kDominantShare as often as its most frequent. With too few counts (no
  // cntlist.rev, or "gal", tagged once, as a unit of acceleration), every sense: nothing says
  // which is meant.
  bool common_sense(const std::string& lemma, char pos, size_t sense) const {
    if (counts.starts.empty() || sense == 1) return true;
    const std::vector<int> c = sense_counts(lemma, pos);
    const int most = c.empty() ? 0 : *std::max_element(c.begin(), c.end());
    if (most < kMinEvidence) return true;
    if (sense > c.size() || c[sense - 1] == 0) return false;
    return c[sense - 1] >= kDominantShare * most;
  }
  int total_count(const std::string& lemma, char pos) const {
    const std::vector<int> c = sense_counts(lemma, pos);
    return std::accumulate(c.begin(), c.end(), 0);
  }

  // A synset from its data file: "offset lex ss_type w_cnt(hex) word lex_id ... p_cnt ptr..."
  Synset synset(char pos, long offset) const {
    std::ifstream f(data.at(pos == 's' ? 'a' : pos), std::ios::binary);
    f.seekg(offset);
    std::string line;
    std::getline(f, line);
    const auto bar = line.find(" | ");
    const std::vector<std::string> v = fields(line.substr(0, bar));
    Synset s;
    if (v.size() < 4) return s;
    s.lexicographer_file = std::atoi(v[1].c_str());
    const int words = int(std::strtol(v[3].c_str(), nullptr, 16));
    size_t i = 4;
    for (int w = 0; w < words && i + 1 < v.size(); ++w, i += 2) {
      std::string lemma = v[i];
      if (auto paren = lemma.find('('); paren != std::string::npos) lemma.resize(paren);  // adjective markers
      std::transform(lemma.begin(), lemma.end(), lemma.begin(), [](unsigned char c) { return char(std::tolower(c)); });
      s.lemmas.push_back(lemma);
    }
    if (i >= v.size()) return s;
    const int ptrs = std::atoi(v[i].c_str());
    ++i;
    for (int p = 0; p < ptrs && i + 3 < v.size(); ++p, i += 4) s.pointers.push_back({v[i], {std::atol(v[i + 1].c_str()), v[i + 2][0]}});
    return s;
  }
};

std::filesystem::path WordNet::default_dir() {
  if (const char* e = std::getenv("MASKCTL_WORDNET"); e && *e) return e;
  return "/usr/share/wordnet";
}

std::optional<WordNet> WordNet::open(const std::filesystem::path& dir) try {
  auto files = std::make_shared<Files>();
  for (char p : kPos) {
    const auto index = dir / (std::string("index.") + pos_name(p)), data = dir / (std::string("data.") + pos_name(p));
    if (!std::filesystem::exists(index) || !std::filesystem::exists(data)) return std::nullopt;
    files->index.emplace(p, SortedLines(read_text_file(index)));
    files->data.emplace(p, data);
    const auto exc = dir / (std::string(pos_name(p)) + ".exc");
    files->exceptions.emplace(p, SortedLines(std::filesystem::exists(exc) ? read_text_file(exc) : std::string()));
  }
  if (const auto counts = dir / "cntlist.rev"; std::filesystem::exists(counts)) files->counts = SortedLines(read_text_file(counts));
  WordNet w;
  w.files_ = std::move(files);
  return w;
} catch (const Error&) {  // a file there but unreadable: no mapping, as when WordNet is absent
  return std::nullopt;
}

const WordNet* WordNet::shared() {
  static const std::optional<WordNet> w = open(default_dir());
  return w ? &*w : nullptr;
}

std::vector<WordNet::Base> WordNet::base_forms(const std::string& word) const {
  // morphy's detachment rules (WordNet's morph.c), per part of speech.
  static const std::map<char, std::vector<std::pair<std::string, std::string>>> rules = {
      {'n', {{"s", ""}, {"ses", "s"}, {"xes", "x"}, {"zes", "z"}, {"ches", "ch"}, {"shes", "sh"}, {"men", "man"}, {"ies", "y"}}},
      {'v', {{"s", ""}, {"ies", "y"}, {"es", "e"}, {"es", ""}, {"ed", "e"}, {"ed", ""}, {"ing", "e"}, {"ing", ""}}},
      {'a', {{"er", ""}, {"est", ""}, {"er", "e"}, {"est", "e"}}},
      {'r', {}}};
  std::vector<Base> out;
  std::set<std::pair<std::string, char>> seen;
  auto add = [&](const std::string& lemma, char p, const std::string& removed) {
    if (lemma.empty() || files_->index.at(p).find(lemma).empty() || !seen.insert({lemma, p}).second) return;
    out.push_back({lemma, p, removed});
  };
  // Verbs first: prompts are about what a body does.
  for (char p : {'v', 'n', 'a', 'r'}) {
    add(word, p, "");
    const std::vector<std::string> exc = fields(files_->exceptions.at(p).find(word));
    for (size_t i = 1; i < exc.size(); ++i) add(exc[i], p, "");
    for (const auto& [suffix, ending] : rules.at(p))
      if (word.size() > suffix.size() && word.compare(word.size() - suffix.size(), suffix.size(), suffix) == 0)
        add(word.substr(0, word.size() - suffix.size()) + ending, p, suffix);
  }
  return out;
}

std::vector<WordNet::Candidate> WordNet::related(const std::string& word, std::string_view parts) const {
  std::vector<Candidate> out;
  // The word itself is a candidate too: its other inflections may be known ("kick" -> "kicks").
  std::set<std::string> seen;
  auto offer = [&](const Synset& synset, const std::string& how, const std::string& removed) {
    for (const auto& l : synset.lemmas)
      if (l.find('_') == std::string::npos && seen.insert(l).second) out.push_back({l, how, removed});
  };
  std::vector<Base> bases = base_forms(word);
  std::erase_if(bases, [&](const Base& b) { return parts.find(b.pos) == std::string_view::npos; });
  // A part of speech the word is seldom used in is dropped: "down" is an adverb 122 times in the
  // counts and a verb ("to down a drink") 5, and as that verb it would read as "takes".
  std::vector<int> totals;
  totals.reserve(bases.size());
  for (const Base& b : bases) totals.push_back(files_->total_count(b.lemma, b.pos));
  const int most = totals.empty() ? 0 : *std::max_element(totals.begin(), totals.end());
  for (size_t i = 0; i < bases.size(); ++i) {
    const Base& b = bases[i];
    // Only where the share itself is evidence (the word tagged often enough that its 10% is).
    const double minor = kMinorPartOfSpeech * most;
    if (minor >= kMinEvidence && totals[i] < minor) continue;
    const std::vector<long> offsets = files_->senses(b.lemma, b.pos);
    if (offsets.empty()) continue;
    // Sense by sense (WordNet orders them by frequency): its synonyms, the lemmas its derivational
    // and pertainym pointers reach ("quickly" -> "quick"), then, for its common senses only, its
    // hypernyms. A rare sense's synonyms and stems still say what the word means ("quickly" ->
    // "fast" is an untagged sense's); its hypernyms generalise a meaning nobody intended ("sits"
    // as in "sits for a portrait" -> "model" -> "show").
    if (seen.insert(b.lemma).second) out.push_back({b.lemma, "base form", b.removed});  // "waving" -> "wave" -> "waves" first
    for (size_t k = 0; k < offsets.size(); ++k) {
      const Synset sense = files_->synset(b.pos, offsets[k]);
      offer(sense, "synonym", b.removed);
      for (const auto& [sym, to] : sense.pointers)
        if ((sym == "+" || sym == "\\") && parts.find(to.second == 's' ? 'a' : to.second) != std::string_view::npos)
          offer(files_->synset(to.second, to.first), "derivation", b.removed);  // a noun's verb is no noun
      if (!files_->common_sense(b.lemma, b.pos, k + 1)) continue;
      // A number's hypernym is "digit" or "figure", a kind of number, which the captions use for
      // something else ("a figure walks"): "on one leg" would gain a subject.
      if (b.pos == 'n' && sense.lexicographer_file == kNounQuantity) continue;
      std::vector<Synset> level{sense};
      for (int depth = 0; depth < 2; ++depth) {
        std::vector<Synset> next;
        for (const Synset& s : level)
          for (const auto& [sym, to] : s.pointers)
            if (sym == "@" || sym == "@i") next.push_back(files_->synset(to.second, to.first));
        for (const Synset& s : next) offer(s, "hypernym", b.removed);
        level = std::move(next);
      }
    }
  }
  return out;
}

std::string_view parts_of_speech_after(const std::string& previous) {
  // Determiners that are never a pronoun standing alone ("that", "her", "this" can be, and a verb
  // may follow them: "a person that strolls").
  static const std::set<std::string, std::less<>> kDeterminers = {"a", "an", "the", "his", "their", "its", "my", "your", "our", "every", "each", "another"};
  return kDeterminers.count(previous) ? std::string_view("na") : WordNet::kAnyPartOfSpeech;
}

namespace {

std::optional<WordMapping> first_known(const std::vector<WordNet::Candidate>& candidates, const std::string& word,
                                       const std::function<bool(const std::string&)>& known) {
  for (const auto& c : candidates) {
    // The word's own inflection first ("strolls" -> "walk" + "s"), then the lemma's other
    // regular forms (the captions say "sprints", a user "sprinting"), then the lemma itself.
    std::vector<std::string> forms;
    auto inflect = [&](const std::string& suffix) {
      if (suffix.empty()) return;
      const std::string& l = c.lemma;
      if (l.size() > 1 && l.back() == 'e' && (suffix == "ing" || suffix == "ed")) forms.push_back(l.substr(0, l.size() - 1) + suffix);
      else if (l.size() > 1 && l.back() == 'y' && (suffix == "s" || suffix == "es")) forms.push_back(l.substr(0, l.size() - 1) + "ies");
      forms.push_back(l + suffix);
    };
    inflect(c.removed);
    for (const char* suffix : {"s", "es", "ing", "ed"}) inflect(suffix);
    forms.push_back(c.lemma);
    for (const auto& f : forms)
      if (known(f)) return WordMapping{word, f, c.how};
  }
  return std::nullopt;
}

}  // namespace

std::optional<WordMapping> map_to_known(const WordNet& wordnet, const std::string& word, const std::function<bool(const std::string&)>& known,
                                        std::string_view parts) {
  return first_known(wordnet.related(word, parts), word, known);
}

std::optional<WordMapping> map_light_verb(const WordNet& wordnet, const std::string& word, const std::string& next) {
  static const std::set<std::string, std::less<>> kArticles = {"a", "an", "another", "some"};
  static const std::set<std::string, std::less<>> kLightVerbs = {"take", "do", "perform", "make", "give", "have", "execute"};
  if (!kArticles.count(next)) return std::nullopt;
  for (const auto& b : wordnet.base_forms(word))
    if (b.pos == 'v' && kLightVerbs.count(b.lemma)) return WordMapping{word, "", "light verb"};
  return std::nullopt;
}

}  // namespace maskctl::data
