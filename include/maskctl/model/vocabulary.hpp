#pragma once
// Caption words -> ids for the in-project text encoder. Id 0 = padding, 1 = unknown word.
// An unknown word is reported (which word), never a crash.
#include <map>
#include <string>
#include <vector>

namespace maskctl::model {

class Vocabulary {
 public:
  Vocabulary() = default;
  explicit Vocabulary(std::vector<std::string> words);
  static constexpr int kPad = 0, kUnknown = 1;
  int size() const { return int(words_.size()) + 2; }
  // Ids of the caption's words; unknown words are appended to `unknown` (if given).
  std::vector<int64_t> encode(const std::string& caption, std::vector<std::string>* unknown = nullptr) const;
  const std::vector<std::string>& words() const { return words_; }

 private:
  std::vector<std::string> words_;
  std::map<std::string, int> index_;
};

}  // namespace maskctl::model
