#pragma once
// WordNet 3.0 as Debian's wordnet-base installs it (/usr/share/wordnet, or MASKCTL_WORDNET): maps
// a word the captions never used onto one they did, so "a person strolls forward" keeps its verb.
// Read in place: the index files are sorted (binary search over their lines) and a synset's
// offset is its byte offset in the data file, so nothing is loaded beyond the index lines.
//
// A word's base forms come from morphy (the exception lists, then the suffix rules); the
// candidates, in the order tried, are the base form itself, then sense by sense (WordNet's
// frequency order) its synonyms, the lemmas its derivational and pertainym pointers reach, and its
// hypernyms breadth-first (two levels). A candidate is tried with the word's own inflection first
// ("strolls" -> "walk" -> "walks"), then the other regular ones.
//
// Hypernyms are taken only from a word's common senses, and parts of speech it is seldom used in
// are skipped, by the sense counts of cntlist.rev (the Brown corpus's tags): a wrong reading
// changes the motion, where a dropped word only loses it ("down", an adverb 122 times and a verb
// 5, would read as "takes").
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace maskctl::data {

class WordNet {
 public:
  // The folder with index.noun, data.noun, verb.exc, ...; nullopt when it is not there.
  static std::optional<WordNet> open(const std::filesystem::path& dir);
  // MASKCTL_WORDNET, else /usr/share/wordnet.
  static std::filesystem::path default_dir();
  // A shared instance of default_dir(), opened on first use; null when absent.
  static const WordNet* shared();

  struct Base {
    std::string lemma;
    char pos;             // 'n', 'v', 'a', 'r'
    std::string removed;  // the suffix morphy took off ("s", "ing"; "" for the word itself)
  };
  std::vector<Base> base_forms(const std::string& word) const;
  struct Candidate {
    std::string lemma, how;  // how: "base form", "synonym", "derivation", "hypernym" (or "light verb")
    std::string removed;     // the suffix the word's base form lost, to put back on the lemma
  };
  // Candidates for `word`, in the order to try (see above), without duplicates, from the parts of
  // speech in `parts` ("vnar": all; "na" after an article, where a verb cannot stand).
  std::vector<Candidate> related(const std::string& word, std::string_view parts = kAnyPartOfSpeech) const;
  static constexpr std::string_view kAnyPartOfSpeech = "vnar";

 private:
  struct Files;
  std::shared_ptr<const Files> files_;
};

struct WordMapping {
  std::string word, known, how;  // known empty: the word is dropped (see map_light_verb)
};

// The first candidate of `word` that `known` accepts, or nullopt.
std::optional<WordMapping> map_to_known(const WordNet& wordnet, const std::string& word, const std::function<bool(const std::string&)>& known,
                                        std::string_view parts = WordNet::kAnyPartOfSpeech);

// A light verb before its noun ("gives a bow", "makes a turn"): the noun says what is done, and
// any light verb the captions know would add its own captions' motion ("takes" is a walk's, in
// "takes a few steps"), so it is dropped: a mapping with `known` empty. nullopt when `word` is no
// light verb (by its base forms) or `next` is no article.
std::optional<WordMapping> map_light_verb(const WordNet& wordnet, const std::string& word, const std::string& next);

// The parts of speech a word can be after `previous` (the word before it, "" at the start): after
// an article or a possessive only a noun or an adjective ("ducks under a beam" is the timber, not
// "beams" the smile), otherwise any.
std::string_view parts_of_speech_after(const std::string& previous);

}  // namespace maskctl::data
