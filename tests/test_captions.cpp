#include <gtest/gtest.h>

#include "maskctl/core/error.hpp"
#include "maskctl/data/captions.hpp"

using namespace maskctl;

static data::PhraseTable shipped() {
  return data::read_phrase_table(std::filesystem::path(MASKCTL_SOURCE_DIR) / "data/captions/bandai_namco.yaml");
}

TEST(Captions, SwapLeftRightWholeWordsOnly) {
  EXPECT_EQ(data::swap_left_right("waves the left hand, then the right"), "waves the right hand, then the left");
  EXPECT_EQ(data::swap_left_right("leftover righteous"), "leftover righteous");
  EXPECT_EQ(data::swap_left_right("Left"), "Right");
}

TEST(Captions, DeterministicAndNatural) {
  auto t = shipped();
  auto a = data::make_captions(t, "walk", "exhausted", 3, 42), b = data::make_captions(t, "walk", "exhausted", 3, 42);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), 3u);
  for (const auto& s : a) {
    EXPECT_TRUE(s.find("walk") != std::string::npos || s.find("steps") != std::string::npos) << s;
    EXPECT_EQ(s.find("  "), std::string::npos) << s;
    EXPECT_EQ(s.find('{'), std::string::npos) << s;
  }
  EXPECT_THROW(data::make_captions(t, "fly", "normal", 2, 1), Error);
}

TEST(Captions, EveryBandaiLabelHasPhrases) {
  auto t = shipped();
  for (const char* c : {"walk", "run", "dash", "walk-back", "walk-left", "walk-right", "bow", "bye", "guide", "byebye",
                        "respond", "call", "punch", "kick", "slash", "dance-long", "dance-short", "walk-turn-left",
                        "walk-turn-right", "wave-both-hands", "wave-left-hand", "wave-right-hand",
                        "raise-up-both-hands", "raise-up-left-hand", "raise-up-right-hand"})
    EXPECT_TRUE(t.contents.count(c)) << c;
  for (const char* s : {"normal", "happy", "sad", "angry", "proud", "not-confident", "masculinity", "feminine", "childish",
                        "old", "tired", "active", "musical", "giant", "chimpira", "elderly", "exhausted", "masculine",
                        "youthful"})
    EXPECT_TRUE(t.styles.count(s)) << s;
}

TEST(Captions, TokenizeAndTableErrors) {
  EXPECT_EQ(data::tokenize_words("A person walks, FAST!"), (std::vector<std::string>{"a", "person", "walks", "fast"}));
  try {
    data::parse_phrase_table("templates: [a]\nsubjects: [b]\ncontents: {}\nstyle: {}\n", "p.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'styles'"), std::string::npos) << e.what();
  }
}

TEST(Captions, MultiByteLettersStayInTheirWord) {
  EXPECT_EQ(data::tokenize_words("ÜBER fast läuft"), (std::vector<std::string>{"\xc3\x9c" "ber", "fast", "l\xc3\xa4" "uft"}));
  EXPECT_EQ(data::tokenize_words("走る, walks!"), (std::vector<std::string>{"走る", "walks"}));
}

// Against the Unicode standard's table of well-formed byte sequences (Table 3-7), by hand.
TEST(Captions, Utf8IsCheckedByTheStandardsTable) {
  for (const char* good : {"", "a person walks", "l\xc3\xa4uft", "\xe8\xb5\xb0", "\xf0\x9f\x8f\x83", "\xef\xbf\xbd", "\xf4\x8f\xbf\xbf"})
    EXPECT_TRUE(data::is_utf8(good)) << good;
  for (const char* bad : {"\xff\xfe bad", "\x80", "caf\xe9", "\xc0\xaf", "\xe0\x80\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\xc3", "\xe8\xb5",
                          "\xf0\x9f\x8f"})
    EXPECT_FALSE(data::is_utf8(bad)) << testing::PrintToString(std::string(bad));
}
