// The YAML loader every spec goes through (core/yaml_util.hpp): keys given twice.
#include <gtest/gtest.h>

#include <string>

#include "maskctl/core/error.hpp"
#include "maskctl/core/yaml_util.hpp"

using namespace maskctl;

static std::string load_error(const std::string& text) {
  try {
    yaml::load(text, "spec.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(YamlLoad, AKeyGivenTwiceInOneMappingIsRefusedAtItsSecondLine) {
  EXPECT_EQ(load_error("a: 1\nb:\n  c: 2\n  d: 3\nlist:\n  - {c: 1}\n  - {c: 2}\n"), "");  // the same key in other maps
  std::string e = load_error("a: 1\nb:\n  - x: 1\n    y: 2\n    x: 3\n");
  EXPECT_NE(e.find("spec.yaml:5:5"), std::string::npos) << e;
  EXPECT_NE(e.find("'x' is given twice"), std::string::npos) << e;
  e = load_error("top: {k: 1, k: 2}\n");  // a flow mapping too
  EXPECT_NE(e.find("'k' is given twice"), std::string::npos) << e;
}

// Nine levels of nine aliases each: 9^9 (387 million) paths to the leaf. The walk visits each
// collection once, so this loads at once; walked path by path it would not end.
TEST(YamlLoad, AnAliasBombIsWalkedOncePerCollection) {
  std::string text = "l0: &l0 [x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level < 10; ++level) {
    const std::string prev = "*l" + std::to_string(level - 1);
    text += "l" + std::to_string(level) + ": &l" + std::to_string(level) + " [" + prev;
    for (int k = 1; k < 9; ++k) text += ", " + prev;
    text += "]\n";
  }
  EXPECT_EQ(load_error(text), "");
  EXPECT_NE(load_error(text + "m: &m {a: 1}\nn: [*m, *m, {b: 1, b: 2}]\n").find("'b' is given twice"), std::string::npos);
}
