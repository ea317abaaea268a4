// WordNet mapping of a user's words onto the captions' vocabulary, on paraphrases written for
// this test (none of these words occurs in the caption tables). The expected readings are what
// a person would accept; WordNet 3.0's own entries decide them, so these check the reader
// (index search, data offsets, morphy, pointers) against the database.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "maskctl/data/wordnet.hpp"
#include "maskctl/model/vocabulary.hpp"

using namespace maskctl;

namespace {

// A part of the shipped model's vocabulary (models/default/t2m.ckpt).
const std::set<std::string> kKnown = {"a", "person", "walks", "walking", "runs", "jogs", "sprints", "waves", "wave", "kicks", "punches",
                                      "woman", "man", "forward", "fast", "angry", "bows", "moves", "turns", "steps", "dashes"};

const data::WordNet* wordnet() {
  static const std::optional<data::WordNet> w = data::WordNet::open(data::WordNet::default_dir());
  return w ? &*w : nullptr;
}

}  // namespace

TEST(WordNet, ParaphrasesMapOntoTheCaptionsWords) {
  if (!wordnet()) GTEST_SKIP() << "WordNet is not installed (Debian: wordnet-base)";
  auto known = [](const std::string& w) { return kKnown.count(w) > 0; };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"strolls", "walks"},  {"ambles", "walks"},    {"trudges", "walks"}, {"somebody", "person"}, {"sprinting", "sprints"},
      {"jogging", "jogs"},   {"waving", "waves"},    {"kicked", "kicks"},  {"punched", "punches"}, {"lady", "woman"},
      {"gentleman", "man"},  {"quickly", "fast"},    {"walked", "walks"}, {"hops", "moves"}};
  for (const auto& [word, expect] : cases) {
    auto m = data::map_to_known(*wordnet(), word, known);
    ASSERT_TRUE(m) << word;
    EXPECT_EQ(m->known, expect) << word << " (" << m->how << ")";
  }
  EXPECT_FALSE(data::map_to_known(*wordnet(), "xqzzy", known));  // not a word at all
}

// The captions' light verbs ("shows", "puts", "takes", "points", "makes") sit in some synset of
// almost any verb's, through a sense no user means: "sits" as in "sits for a portrait" -> "model"
// -> "show"; "down" as the verb of "down a drink". A wrong reading changes the motion, so no
// reading is the right answer; a word's everyday senses still map.
TEST(WordNet, ARareSenseOrPartOfSpeechGivesNoReading) {
  if (!wordnet()) GTEST_SKIP() << "WordNet is not installed (Debian: wordnet-base)";
  if (!std::filesystem::exists(data::WordNet::default_dir() / "cntlist.rev")) GTEST_SKIP() << "no cntlist.rev (sense counts)";
  std::set<std::string> with_light_verbs = kKnown;
  for (const char* w : {"shows", "puts", "takes", "points", "makes", "come", "back", "runs", "dances", "sprints", "jogs", "person", "strikes"})
    with_light_verbs.insert(w);
  auto known = [&](const std::string& w) { return with_light_verbs.count(w) > 0; };
  for (const char* word : {"sits", "sitting", "stands", "lies", "down", "defends", "blocks", "balances"}) {
    auto m = data::map_to_known(*wordnet(), word, known);
    EXPECT_FALSE(m) << word << " read as '" << m->known << "' (" << m->how << ")";
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"spins", "turns"}, {"jog", "jogs"}, {"sprint", "sprints"}, {"dance", "dances"}, {"quickly", "fast"},
      {"strolls", "walks"}, {"hops", "moves"}, {"lady", "woman"}, {"somebody", "person"}};
  for (const auto& [word, expect] : cases) {
    auto m = data::map_to_known(*wordnet(), word, known);
    ASSERT_TRUE(m) << word;
    EXPECT_EQ(m->known, expect) << word << " (" << m->how << ")";
  }
}

// After an article a word is a noun or an adjective: "ducks under a beam" is the timber, and as
// the verb ("beams", smiles) it would read as one of the captions' verbs.
TEST(WordNet, AfterAnArticleAWordIsNotReadAsAVerb) {
  if (!wordnet()) GTEST_SKIP() << "WordNet is not installed (Debian: wordnet-base)";
  EXPECT_EQ(data::parts_of_speech_after("a"), "na");
  EXPECT_EQ(data::parts_of_speech_after("the"), "na");
  EXPECT_EQ(data::parts_of_speech_after("that"), data::WordNet::kAnyPartOfSpeech);  // "a person that strolls"
  EXPECT_EQ(data::parts_of_speech_after(""), data::WordNet::kAnyPartOfSpeech);
  std::set<std::string> with_verbs = kKnown;
  for (const char* w : {"shows", "smiles", "glows", "air"}) with_verbs.insert(w);
  auto known = [&](const std::string& w) { return with_verbs.count(w) > 0; };
  auto as_verb = data::map_to_known(*wordnet(), "beams", known, "v");
  ASSERT_TRUE(as_verb);  // the verb does map: the test below is not vacuous
  auto after_article = data::map_to_known(*wordnet(), "beam", known, data::parts_of_speech_after("a"));
  if (after_article) {
    // "air" is the verb "beam" (to broadcast) reached by a derivation pointer: a noun's verb.
    for (const char* verb : {"shows", "smiles", "glows", "air"}) EXPECT_NE(after_article->known, verb) << after_article->how;
  }
  // A verb the captions know keeps its reading after a subject.
  auto stroll = data::map_to_known(*wordnet(), "strolls", known, data::parts_of_speech_after("person"));
  ASSERT_TRUE(stroll);
  EXPECT_EQ(stroll->known, "walks");
  const model::Vocabulary v({"a", "person", "walks", "under", "shows", "air"});
  std::vector<std::string> unknown;
  std::vector<data::WordMapping> mapped;
  v.encode("a person walks under a beam", &unknown, &mapped, wordnet());
  for (const auto& m : mapped) EXPECT_TRUE(m.known != "shows" && m.known != "air") << m.word << " read as " << m.known;
}

TEST(WordNet, MorphyFindsBaseFormsFromRulesAndExceptions) {
  if (!wordnet()) GTEST_SKIP() << "WordNet is not installed (Debian: wordnet-base)";
  auto has = [](const std::vector<data::WordNet::Base>& b, const std::string& lemma, char pos) {
    for (const auto& x : b)
      if (x.lemma == lemma && x.pos == pos) return true;
    return false;
  };
  EXPECT_TRUE(has(wordnet()->base_forms("strolls"), "stroll", 'v'));  // rule: -s
  EXPECT_TRUE(has(wordnet()->base_forms("ran"), "run", 'v'));         // verb.exc
  EXPECT_TRUE(has(wordnet()->base_forms("women"), "woman", 'n'));     // noun.exc / -men
  EXPECT_TRUE(has(wordnet()->base_forms("hurries"), "hurry", 'v'));   // rule: -ies -> y
}

TEST(WordNet, TheVocabularyReadsAMappedWordAsItsKnownOneAndReportsIt) {
  if (!wordnet()) GTEST_SKIP() << "WordNet is not installed (Debian: wordnet-base)";
  const model::Vocabulary v({"a", "person", "walks", "forward"});
  std::vector<std::string> unknown;
  std::vector<data::WordMapping> mapped;
  const auto ids = v.encode("Somebody strolls forward xqzzy", &unknown, &mapped, wordnet());
  ASSERT_EQ(ids.size(), 4u);
  EXPECT_EQ(ids[0], 3);  // person
  EXPECT_EQ(ids[1], 4);  // walks
  EXPECT_EQ(ids[2], 5);  // forward
  EXPECT_EQ(ids[3], model::Vocabulary::kUnknown);
  ASSERT_EQ(mapped.size(), 2u);
  EXPECT_EQ(mapped[0].word, "somebody");
  EXPECT_EQ(mapped[1].known, "walks");
  EXPECT_EQ(unknown, std::vector<std::string>{"xqzzy"});
  std::vector<std::string> unknown2;
  v.encode("somebody strolls", &unknown2, nullptr, nullptr, false);  // mapping off
  EXPECT_EQ(unknown2, (std::vector<std::string>{"somebody", "strolls"}));
}

TEST(WordNet, AMissingFolderIsNoWordNet) { EXPECT_FALSE(data::WordNet::open("/nonexistent/wordnet")); }

TEST(WordNet, ALightVerbIsDroppedForItsNounAndANumberIsNoFigure) {
  if (!wordnet()) GTEST_SKIP() << "WordNet is not installed (Debian: wordnet-base)";
  std::set<std::string> words = kKnown;
  for (const char* w : {"takes", "does", "figure", "says", "bow", "dance", "on", "leg"}) words.insert(w);
  auto known = [&](const std::string& w) { return words.count(w) > 0; };
  // "gives a bow", "made a turn" (morphy's exception list: make): the noun carries the meaning.
  for (const char* w : {"gives", "made", "takes"}) {
    auto m = data::map_light_verb(*wordnet(), w, "a");
    ASSERT_TRUE(m) << w;
    EXPECT_EQ(m->known, "");
    EXPECT_EQ(m->how, "light verb");
  }
  // Not before an article, and not a verb that means something itself.
  EXPECT_FALSE(data::map_light_verb(*wordnet(), "gives", "up"));
  EXPECT_FALSE(data::map_light_verb(*wordnet(), "kicks", "a"));
  // Without it, "gives" read as its hypernym "says": a talking motion.
  ASSERT_TRUE(data::map_to_known(*wordnet(), "gives", known));
  const model::Vocabulary v({"a", "person", "takes", "bow", "says", "figure", "on", "leg", "moves"});
  std::vector<std::string> unknown;
  std::vector<data::WordMapping> mapped;
  const auto ids = v.encode("a person gives a bow", &unknown, &mapped, wordnet());
  ASSERT_EQ(mapped.size(), 1u);
  EXPECT_EQ(mapped[0].word, "gives");
  EXPECT_EQ(mapped[0].known, "");
  EXPECT_TRUE(unknown.empty());
  EXPECT_EQ(ids, v.encode("a person a bow"));
  // A known light verb stays: the captions' own "takes a bow".
  mapped.clear();
  EXPECT_EQ(v.encode("a person takes a bow", nullptr, &mapped, wordnet()).size(), 5u);
  EXPECT_TRUE(mapped.empty());
  // "one" is a number (noun.quantity); its hypernym "figure" is a subject in the captions.
  for (const char* number : {"one", "two"}) {
    auto m = data::map_to_known(*wordnet(), number, known);
    EXPECT_TRUE(!m || m->known != "figure") << number << " read as " << m->known << " (" << m->how << ")";
  }
}
