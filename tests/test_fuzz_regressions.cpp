// Every input a fuzzer ever crashed on is kept as tests/corpus/READER/regress_*: each must now
// give a result or a maskctl::Error, never another exception or a crash.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/data/dataset_file.hpp"
#include "maskctl/data/humanml3d_source.hpp"
#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/retarget.hpp"
#ifdef MASKCTL_TEST_GEOMETRY
#include "maskctl/goals/goal_spec.hpp"
#include "maskctl/scene/mesh_check.hpp"
#include "maskctl/scene/mesh_io.hpp"
#include "maskctl/scene/scene_file.hpp"
#endif
#include <fstream>

using namespace maskctl;
namespace fs = std::filesystem;

TEST(FuzzRegressions, EveryKeptCrashInputIsNowAResultOrAClearError) {
  const std::map<std::string, std::function<void(const std::string&)>> readers = {
      {"npy", [](const std::string& b) { parse_npy(b, "regress.npy"); }},
      {"bvh", [](const std::string& b) { parse_bvh(b, "regress.bvh"); }},
      {"dataset", [](const std::string& b) { data::parse_dataset(b, "regress.bin"); }},
      {"retarget_map", [](const std::string& b) { parse_retarget_map(b, "regress.yaml"); }},
      {"humanml3d_text", [](const std::string& b) { data::parse_caption_lines(b, "regress.txt"); }},
#ifdef MASKCTL_TEST_GEOMETRY
      {"goal_spec", [](const std::string& b) { goals::parse_goal_spec(b, "/nonexistent/regress.yaml"); }},
      {"scene_file", [](const std::string& b) { scene::parse_scene(b, "/nonexistent/regress.yaml"); }},
      // As tests/fuzz/fuzz_mesh.cpp: the first byte picks the format.
      {"mesh", [](const std::string& b) {
         if (b.empty()) return;
         static const char* ext[] = {".obj", ".ply", ".off", ".stl"};
         fs::path p = fs::temp_directory_path() / (std::string("maskctl_regress_mesh") + ext[static_cast<unsigned char>(b[0]) % 4]);
         std::ofstream(p, std::ios::binary) << b.substr(1);
         scene::TriangleMesh m = scene::read_mesh(p), r;
         scene::check_and_repair(m, r);
       }},
#endif
  };
  int checked = 0;
  for (const auto& [reader, run] : readers) {
    fs::path dir = fs::path(MASKCTL_SOURCE_DIR) / "tests/corpus" / reader;
    if (!fs::exists(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().filename().string().rfind("regress_", 0) != 0) continue;
      ++checked;
      try {
        run(read_text_file(e.path()));
      } catch (const Error&) {
      } catch (const std::exception& x) {
        ADD_FAILURE() << e.path() << ": " << x.what();
      }
    }
  }
  EXPECT_GE(checked, 1);
}
