#include "maskctl/model/vocabulary.hpp"

#include "maskctl/data/captions.hpp"

namespace maskctl::model {

Vocabulary::Vocabulary(std::vector<std::string> words) : words_(std::move(words)) {
  for (size_t i = 0; i < words_.size(); ++i) index_[words_[i]] = int(i) + 2;
}

std::vector<int64_t> Vocabulary::encode(const std::string& caption, std::vector<std::string>* unknown) const {
  std::vector<int64_t> ids;
  for (const auto& w : data::tokenize_words(caption)) {
    auto it = index_.find(w);
    if (it == index_.end()) {
      ids.push_back(kUnknown);
      if (unknown) unknown->push_back(w);
    } else {
      ids.push_back(it->second);
    }
  }
  if (ids.empty()) ids.push_back(kUnknown);
  return ids;
}

}  // namespace maskctl::model
