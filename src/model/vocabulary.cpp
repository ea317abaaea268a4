#include "maskctl/model/vocabulary.hpp"

#include "maskctl/data/captions.hpp"

namespace maskctl::model {

Vocabulary::Vocabulary(std::vector<std::string> words) : words_(std::move(words)) {
  for (size_t i = 0; i < words_.size(); ++i) index_[words_[i]] = int(i) + 2;
}

std::vector<int64_t> Vocabulary::encode(const std::string& caption, std::vector<std::string>* unknown, std::vector<data::WordMapping>* mapped,
                                        const data::WordNet* wordnet, bool use_wordnet) const {
  std::vector<int64_t> ids;
  const std::vector<std::string> words = data::tokenize_words(caption);
  for (size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    auto it = index_.find(w);
    if (it == index_.end() && use_wordnet && !wordnet) wordnet = data::WordNet::shared();
    const auto known = [&](const std::string& k) { return index_.count(k) > 0; };
    if (it == index_.end() && wordnet)
      if (auto m = i + 1 < words.size() ? data::map_light_verb(*wordnet, w, words[i + 1]) : std::nullopt;
          m || (m = data::map_to_known(*wordnet, w, known, data::parts_of_speech_after(i > 0 ? words[i - 1] : std::string())))) {
        if (!m->known.empty()) ids.push_back(index_.at(m->known));
        if (mapped) mapped->push_back(*m);
        continue;
      }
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
