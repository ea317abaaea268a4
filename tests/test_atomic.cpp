#include <gtest/gtest.h>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "test_util.hpp"

using namespace maskctl;

TEST(AtomicFile, FailedWriteKeepsOldFileAndLeavesNoTemp) {
  auto dir = test::temp_dir("atomic");
  write_text_atomically(dir / "out.txt", "old");
  EXPECT_THROW(write_file_atomically(dir / "out.txt",
                                     [](std::ostream& o) {
                                       o << "half";
                                       throw Error("simulated failure");
                                     }),
               Error);
  EXPECT_EQ(read_text_file(dir / "out.txt"), "old");
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) (void)e, ++n;
  EXPECT_EQ(n, 1);
  write_text_atomically(dir / "out.txt", "new");
  EXPECT_EQ(read_text_file(dir / "out.txt"), "new");
}

TEST(AtomicFile, MissingFileErrorNamesPath) {
  try {
    read_text_file("/nonexistent/x.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.yaml"), std::string::npos);
  }
}

// "" or "dir/" names no file: refused before anything is written, where the rename used to fail
// with "No such file or directory", and the motion export used to write hidden .npy/.bvh/.json.
TEST(AtomicFile, APathThatNamesNoFileIsRefusedAndWritesNothing) {
  auto dir = test::temp_dir("atomic_nofile");
  for (const std::filesystem::path& p : {std::filesystem::path(), dir / ""}) {
    try {
      write_text_atomically(p, "x");
      FAIL() << "wrote " << p;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("names no file"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}
