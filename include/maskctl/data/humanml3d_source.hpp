#pragma once
// Reads a HumanML3D tree unchanged: new_joint_vecs/ID.npy [T,263], texts/ID.txt with
// `caption#tokens#start#end` lines, train.txt / val.txt / test.txt (one ID a line), and
// Mean.npy / Std.npy when present. A caption with start/end > 0 becomes its own sub-clip.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "maskctl/data/dataset_file.hpp"

namespace maskctl::data {

struct CaptionLine {
  std::string caption;
  double start = 0, end = 0;  // seconds; 0,0 = the whole clip
};

// Parses one texts/ID.txt; errors name the file and line.
std::vector<CaptionLine> parse_caption_lines(const std::string& text, const std::string& name);
// Parses a split file: one ID a line, blank lines ignored; an ID with '/' or '..' is refused.
std::vector<std::string> parse_split_file(const std::string& text, const std::string& name);

std::vector<Clip> read_humanml3d_tree(const std::filesystem::path& dir,
                                      std::vector<std::pair<std::string, std::string>>& skipped,
                                      std::vector<float>* mean, std::vector<float>* std);

}  // namespace maskctl::data
