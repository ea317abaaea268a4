#pragma once
// Natural captions from (content, style) labels, using a phrasing table (a YAML data file).
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace maskctl::data {

struct StylePhrases {
  std::vector<std::string> manner, adverb, subject;
};

struct PhraseTable {
  std::vector<std::string> templates;
  std::vector<std::string> subjects;
  std::map<std::string, std::vector<std::string>> contents;
  std::map<std::string, StylePhrases> styles;
};

PhraseTable read_phrase_table(const std::filesystem::path& path);
PhraseTable parse_phrase_table(const std::string& yaml_text, const std::string& name);

// Up to `count` distinct captions for a clip, chosen deterministically from `seed`.
// Throws naming the label when content or style is not in the table.
std::vector<std::string> make_captions(const PhraseTable& table, const std::string& content,
                                       const std::string& style, int count, uint64_t seed);

// Swaps the words "left" and "right" (for mirrored clips).
std::string swap_left_right(const std::string& text);

// Lower-cased words of a caption (letters, digits and apostrophes).
std::vector<std::string> tokenize_words(const std::string& text);

// Whether `text` is well-formed UTF-8 (no stray continuation byte, overlong form, surrogate or
// code point past U+10FFFF): a prompt goes into JSON, which must be UTF-8.
bool is_utf8(std::string_view text);

}  // namespace maskctl::data
