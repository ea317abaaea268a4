#include "maskctl/core/yaml_util.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "maskctl/core/atomic_file.hpp"

namespace maskctl::yaml {

Where where(const std::string& file, const YAML::Node& node, const std::string& key) {
  Where w{file, 0, 0, key};
  if (node.IsDefined() && node.Mark().line >= 0) {
    w.line = node.Mark().line + 1;
    w.column = node.Mark().column + 1;
  }
  return w;
}

// yaml-cpp keeps both entries of a key given twice and returns the first, so a goal with two
// 'type' lines is silently the first type. Every map in the document is checked; a collection
// reached again through an alias is walked once (an alias bomb of nested lists or maps must not
// make this exponential).
static void refuse_duplicate_keys(const std::string& file, const YAML::Node& root) {
  std::vector<YAML::Node> todo{root};
  std::set<int> walked;  // collections, by their position in the text
  while (!todo.empty()) {
    YAML::Node n = todo.back();
    todo.pop_back();
    if (!n.IsSequence() && !n.IsMap()) continue;
    if (n.Mark().pos >= 0 && !walked.insert(n.Mark().pos).second) continue;
    if (n.IsSequence()) {
      for (const auto& child : n) todo.push_back(child);
    } else {
      std::set<std::string> keys;
      for (auto it = n.begin(); it != n.end(); ++it) {
        if (it->first.IsScalar() && !keys.insert(it->first.Scalar()).second)
          throw Error(where(file, it->first, it->first.Scalar()), "key '" + it->first.Scalar() + "' is given twice in one mapping");
        todo.push_back(it->second);
      }
    }
  }
}

YAML::Node load(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error({file, e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
  }
  refuse_duplicate_keys(file, root);
  return root;
}

YAML::Node load_file(const std::string& path) { return load(read_text_file(path), path); }

static size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t bd = SIZE_MAX;
  for (const auto& c : candidates) {
    size_t d = edit_distance(word, c);
    if (d < bd) {
      bd = d;
      best = c;
    }
  }
  return best;
}

void check_keys(const std::string& file, const YAML::Node& map, const std::vector<std::string>& allowed,
                const std::string& context) {
  if (!map.IsMap()) throw Error(where(file, map, context), "expected a mapping for " + context);
  for (auto it = map.begin(); it != map.end(); ++it) {
    std::string k = it->first.as<std::string>();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
      throw Error(where(file, it->first, k), "unknown key '" + k + "' in " + context + " (did you mean '" +
                                                 nearest(k, allowed) + "'?)");
  }
}

YAML::Node require(const std::string& file, const YAML::Node& map, const std::string& key) {
  if (!map.IsMap()) throw Error(where(file, map, key), "expected a mapping holding '" + key + "'");
  YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) throw Error(where(file, map, key), "missing required key '" + key + "'");
  return n;
}

double number(const std::string& file, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) throw Error(where(file, node, key), "expected a number for '" + key + "'");
  double v;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw Error(where(file, node, key), "expected a number for '" + key + "', found '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v))
    throw Error(where(file, node, key), "expected a finite number for '" + key + "', found '" + node.Scalar() + "'");
  return v;
}

int integer(const std::string& file, const YAML::Node& node, const std::string& key) {
  double v = number(file, node, key);
  if (v != std::floor(v) || std::abs(v) > 2e9)
    throw Error(where(file, node, key), "expected an integer for '" + key + "', found '" + node.Scalar() + "'");
  return int(v);
}

std::string string(const std::string& file, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) throw Error(where(file, node, key), "expected a string for '" + key + "'");
  return node.Scalar();
}

bool boolean(const std::string& file, const YAML::Node& node, const std::string& key) {
  try {
    if (node.IsScalar()) return node.as<bool>();
  } catch (const YAML::Exception&) {
  }
  throw Error(where(file, node, key), "expected true or false for '" + key + "'");
}

std::vector<double> numbers(const std::string& file, const YAML::Node& node, const std::string& key,
                            size_t expected_size) {
  if (!node.IsSequence())
    throw Error(where(file, node, key), "expected a list of numbers for '" + key + "'");
  if (expected_size && node.size() != expected_size)
    throw Error(where(file, node, key), "expected " + std::to_string(expected_size) + " numbers for '" + key +
                                            "', found " + std::to_string(node.size()));
  std::vector<double> v;
  for (const auto& n : node) v.push_back(number(file, n, key));
  return v;
}

}  // namespace maskctl::yaml
