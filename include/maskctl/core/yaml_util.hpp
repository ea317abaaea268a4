#pragma once
// Helpers that turn yaml-cpp nodes into checked values with errors that carry file, line and
// column (yaml-cpp marks), and that suggest the nearest valid key for a misspelt one.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "maskctl/core/error.hpp"

namespace maskctl::yaml {

Where where(const std::string& file, const YAML::Node& node, const std::string& key = "");

YAML::Node load(const std::string& text, const std::string& file);
YAML::Node load_file(const std::string& path);

// Refuses keys of a map not in `allowed`, naming the nearest allowed one.
void check_keys(const std::string& file, const YAML::Node& map, const std::vector<std::string>& allowed,
                const std::string& context);

double number(const std::string& file, const YAML::Node& node, const std::string& key);
int integer(const std::string& file, const YAML::Node& node, const std::string& key);
std::string string(const std::string& file, const YAML::Node& node, const std::string& key);
bool boolean(const std::string& file, const YAML::Node& node, const std::string& key);
// A required child of a map.
YAML::Node require(const std::string& file, const YAML::Node& map, const std::string& key);
std::vector<double> numbers(const std::string& file, const YAML::Node& node, const std::string& key,
                            size_t expected_size = 0);

std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace maskctl::yaml
