#pragma once
// Caption words -> ids for the in-project text encoder. Id 0 = padding, 1 = unknown word.
// An unknown word is mapped onto a known one through WordNet when it is installed
// (data/wordnet.hpp: "strolls" -> "walks"), and reported either way, never a crash.
#include <map>
#include <string>
#include <vector>

#include "maskctl/data/wordnet.hpp"

namespace maskctl::model {

class Vocabulary {
 public:
  Vocabulary() = default;
  explicit Vocabulary(std::vector<std::string> words);
  static constexpr int kPad = 0, kUnknown = 1;
  int size() const { return int(words_.size()) + 2; }
  // Ids of the caption's words. Unknown words WordNet maps go to `mapped`, the rest to `unknown`
  // (each if given). `wordnet` null: WordNet::shared(), opened at the first unknown word;
  // `use_wordnet` false: no mapping.
  std::vector<int64_t> encode(const std::string& caption, std::vector<std::string>* unknown = nullptr,
                              std::vector<data::WordMapping>* mapped = nullptr, const data::WordNet* wordnet = nullptr,
                              bool use_wordnet = true) const;
  const std::vector<std::string>& words() const { return words_; }

 private:
  std::vector<std::string> words_;
  std::map<std::string, int> index_;
};

}  // namespace maskctl::model
