#include <gtest/gtest.h>

#include <fstream>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/data/build_dataset.hpp"
#include "maskctl/data/humanml3d_source.hpp"
#include "maskctl/features/humanml3d.hpp"
#include "test_util.hpp"

using namespace maskctl;
namespace fs = std::filesystem;

static data::Clip tiny_clip(const std::string& name, int frames) {
  data::Clip c;
  c.name = name;
  c.captions = {"a person walks", "someone walks ahead"};
  c.frames = frames;
  c.features.assign(size_t(frames - 1) * 263, 0.25f);
  c.joints.assign(size_t(frames) * 66, -1.f);
  return c;
}

TEST(DatasetFile, RoundTripAndCorruption) {
  auto dir = test::temp_dir("dsfile");
  std::vector<data::Clip> clips = {tiny_clip("a", 3), tiny_clip("b", 5)};
  clips[1].split = data::Split::kTest;
  clips[1].mirrored = true;
  data::write_dataset(dir / "d.bin", clips);
  auto back = data::read_dataset(dir / "d.bin");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].name, "b");
  EXPECT_EQ(back[1].split, data::Split::kTest);
  EXPECT_TRUE(back[1].mirrored);
  EXPECT_EQ(back[1].features, clips[1].features);
  EXPECT_EQ(back[0].captions, clips[0].captions);
  std::string bytes = read_text_file(dir / "d.bin");
  EXPECT_THROW(data::parse_dataset(bytes.substr(0, bytes.size() / 2), "half.bin"), Error);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  try {
    data::parse_dataset(flipped, "flip.bin");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos);
  }
  std::string ver = bytes;
  ver[8] = 9;
  EXPECT_THROW(data::parse_dataset(ver, "v.bin"), Error);
}

TEST(DatasetStats, GroupStdAndTrainOnly) {
  std::vector<data::Clip> clips = {tiny_clip("a", 3), tiny_clip("b", 3)};
  for (size_t i = 0; i < clips[0].features.size(); ++i) clips[0].features[i] = float(i % 263 < 4 ? (i / 263) * 2.0 : 1.0);
  clips[1].split = data::Split::kVal;
  clips[1].features.assign(clips[1].features.size(), 100.f);  // must not leak into the stats
  std::vector<float> mean, sd;
  data::feature_stats(clips, data::Split::kTrain, mean, sd);
  // Rows 0 and 1 of clip a: channel 0 takes 0 and 2 -> mean 1, std 1.
  EXPECT_NEAR(mean[0], 1.f, 1e-6);
  EXPECT_NEAR(sd[0], 1.f, 1e-6);
  EXPECT_NEAR(mean[100], 1.f, 1e-6);
  EXPECT_NEAR(sd[100], 1e-4f, 1e-9);  // constant channel: floored
}

TEST(DatasetSplit, DeterministicByTake) {
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 2000; ++i) counts[int(data::split_of_take("take" + std::to_string(i), 0.05, 0.1))]++;
  EXPECT_EQ(data::split_of_take("dataset-2_walk_normal_001", 0.05, 0.1), data::split_of_take("dataset-2_walk_normal_001", 0.05, 0.1));
  EXPECT_NEAR(counts[2] / 2000.0, 0.10, 0.025);
  EXPECT_NEAR(counts[1] / 2000.0, 0.05, 0.02);
}

TEST(DatasetBuild, BandaiSampleTree) {
  auto dir = test::sample_dir();
  if (!fs::exists(dir)) GTEST_SKIP() << "no data";
  auto out = test::temp_dir("build");
  data::BuildOptions o;
  o.source = "bvh:" + dir.string();
  o.out = out;
  o.phrases = fs::path(MASKCTL_SOURCE_DIR) / "data/captions/bandai_namco.yaml";
  o.progress = false;
  o.threads = 2;
  auto rep = data::build_dataset(o);
  EXPECT_EQ(rep.files_seen, 13);
  EXPECT_EQ(rep.clips + int(rep.skipped.size()), 13);
  EXPECT_EQ(rep.clips_written, 2 * rep.clips);
  EXPECT_GT(rep.vocabulary, 10);
  auto clips = data::read_dataset(out / "dataset.bin");
  ASSERT_EQ(int(clips.size()), rep.clips_written);
  // Mirrored copy: same take, same split, left/right swapped in captions, x negated.
  for (size_t i = 0; i + 1 < clips.size(); i += 2) {
    EXPECT_EQ(clips[i + 1].name, clips[i].name + "#mirror");
    EXPECT_EQ(clips[i + 1].split, clips[i].split);
  }
  EXPECT_EQ(read_npy(out / "mean.npy").size(), 263);
  EXPECT_TRUE(fs::exists(out / "meta.json"));
  // Same input, same output bytes (threads do not change the result).
  auto out2 = test::temp_dir("build2");
  o.out = out2;
  o.threads = 1;
  data::build_dataset(o);
  EXPECT_EQ(read_text_file(out / "dataset.bin"), read_text_file(out2 / "dataset.bin"));
}

TEST(DatasetBuild, HumanML3DTreeWrittenByTheTest) {
  auto root = test::temp_dir("hml");
  fs::create_directories(root / "new_joint_vecs");
  fs::create_directories(root / "texts");
  JointPositions c = features::canonicalize(test::synthetic_turn(61, 0.5));
  auto f = features::from_joints(c);
  write_npy(root / "new_joint_vecs/000001.npy", {60, 263}, f.data());
  write_npy(root / "new_joint_vecs/000002.npy", {60, 263}, f.data());
  write_text_atomically(root / "texts/000001.txt", "a person walks and turns left.#a/DET person/NOUN#0.0#0.0\nsomeone turns#x#0.0#0.0\n");
  write_text_atomically(root / "texts/000002.txt", "first part#x#0.0#1.5\nsecond part#x#1.0#3.0\n");
  write_text_atomically(root / "train.txt", "000001\n");
  write_text_atomically(root / "val.txt", "000002\n");
  write_text_atomically(root / "test.txt", "000003\n");  // missing files -> skipped with a reason
  data::BuildOptions o;
  o.source = "humanml3d:" + root.string();
  o.out = root / "built";
  o.progress = false;
  auto rep = data::build_dataset(o);
  EXPECT_EQ(rep.skipped.size(), 1u);
  auto clips = data::read_dataset(root / "built/dataset.bin");
  ASSERT_EQ(clips.size(), 3u);  // 000001 whole, 000002 in two sub-clips
  EXPECT_EQ(clips[0].captions.size(), 2u);
  EXPECT_EQ(clips[1].frames, 31);  // 0..1.5 s = 30 rows
  // Joints recovered from the features match the synthetic motion.
  EXPECT_NEAR(clips[0].joints[15 * 3 + 1], c.at(0, 15)[1], 1e-4);
  EXPECT_NEAR(clips[0].joints[(50 * 22 + 20) * 3], c.at(50, 20)[0], 1e-3);
}

TEST(DatasetBuild, CaptionAndSplitFileErrors) {
  EXPECT_THROW(data::parse_caption_lines("only#three#fields\n", "t.txt"), Error);
  try {
    data::parse_caption_lines("ok#x#0#0\nbad#x#zero#0\n", "t.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("t.txt:2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(data::parse_split_file("../etc/passwd\n", "s.txt"), Error);
  EXPECT_EQ(data::parse_split_file("a\n\nb\r\n", "s.txt").size(), 2u);
}
