#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <map>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/retarget.hpp"
#include "test_util.hpp"

using namespace maskctl;

namespace {
// An independent BVH reader + FK: a token stream, quaternions, no shared code with the library.
struct RefJoint {
  std::string name;
  int parent;
  Eigen::Vector3d off;
  std::vector<std::string> ch;
};
std::map<std::string, std::vector<Eigen::Vector3d>> reference_fk(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<RefJoint> js;
  std::vector<int> stack;
  std::string tok;
  int last = -1;
  while (in >> tok && tok != "MOTION") {
    if (tok == "ROOT" || tok == "JOINT") {
      RefJoint j;
      in >> j.name;
      j.parent = stack.empty() ? -1 : stack.back();
      js.push_back(j);
      last = int(js.size()) - 1;
    } else if (tok == "End") {
      in >> tok;
      js.push_back({"end", stack.back(), {}, {}});
      last = int(js.size()) - 1;
    } else if (tok == "{") {
      stack.push_back(last);
    } else if (tok == "}") {
      stack.pop_back();
    } else if (tok == "OFFSET") {
      in >> js[size_t(last)].off.x() >> js[size_t(last)].off.y() >> js[size_t(last)].off.z();
    } else if (tok == "CHANNELS") {
      int n;
      in >> n;
      for (int i = 0; i < n; ++i) in >> tok, js[size_t(last)].ch.push_back(tok);
    }
  }
  int frames;
  double ft;
  in >> tok >> frames >> tok >> tok >> ft;
  std::map<std::string, std::vector<Eigen::Vector3d>> out;
  for (int f = 0; f < frames; ++f) {
    std::vector<Eigen::Quaterniond> q(js.size());
    std::vector<Eigen::Vector3d> p(js.size());
    for (size_t i = 0; i < js.size(); ++i) {
      Eigen::Vector3d t = js[i].off;
      Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
      for (const auto& c : js[i].ch) {
        double v;
        in >> v;
        Eigen::Vector3d ax = c[0] == 'X' ? Eigen::Vector3d::UnitX() : c[0] == 'Y' ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
        if (c.find("position") != std::string::npos) t[c[0] - 'X'] = v;
        else r = r * Eigen::Quaterniond(Eigen::AngleAxisd(v * M_PI / 180, ax));
      }
      if (js[i].parent < 0) p[i] = t, q[i] = r;
      else p[i] = p[size_t(js[i].parent)] + q[size_t(js[i].parent)] * t, q[i] = q[size_t(js[i].parent)] * r;
      out[js[i].name].push_back(p[i] / 100.0);
    }
  }
  return out;
}
}  // namespace

TEST(Retarget, ConvertAgreesWithIndependentFk) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data";
  for (const char* clip : {"dataset-1_kick_normal_001.bvh", "dataset-2_walk-turn-left_normal_001.bvh"}) {
    auto ref = reference_fk(dir / clip);
    // 30 fps output: no resampling, frame for frame.
    JointPositions j = bvh_file_to_smpl22(dir / clip, bandai_namco_map(), 30.f);
    ASSERT_EQ(size_t(j.frames), ref["Hips"].size());
    const auto& m = bandai_namco_map();
    double worst = 0;
    for (int t = 0; t < j.frames; ++t)
      for (int k = 0; k < 22; ++k) {
        const auto& s = m.joints[size_t(k)];
        Eigen::Vector3d e = s.b.empty() ? ref[s.a][size_t(t)] : (1 - s.t) * ref[s.a][size_t(t)] + s.t * ref[s.b][size_t(t)];
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(e[c] - j.at(t, k)[c]));
      }
    EXPECT_LT(worst, 1e-5) << clip;
  }
}

TEST(Retarget, ResamplesTo20FpsAndKeepsBonesRigid) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data";
  BvhClip c = read_bvh(dir / "dataset-2_walk_normal_001.bvh");
  JointPositions j = bvh_to_smpl22(c, bandai_namco_map(), 20.f);
  EXPECT_EQ(j.frames, int((c.frames - 1) * 2 / 3) + 1);
  EXPECT_FLOAT_EQ(j.fps, 20.f);
  // Metres, Y up: head well above the feet, 1.3..2.0 m.
  double head = j.at(0, 15)[1] - std::min(j.at(0, 10)[1], j.at(0, 11)[1]);
  EXPECT_GT(head, 1.3);
  EXPECT_LT(head, 2.0);
  // Left forearm length stays constant up to the linear interpolation's chord shortening.
  auto len = [&](int t) {
    Eigen::Vector3f a(j.at(t, 18)), b(j.at(t, 20));
    return (a - b).norm();
  };
  for (int t = 0; t < j.frames; t += 3) EXPECT_NEAR(len(t), len(0), 0.01);
}

TEST(Retarget, ASkeletonWithoutFramesIsRefusedNamingTheFile) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data";
  BvhClip c = read_bvh(dir / "dataset-2_walk_normal_001.bvh");
  c.frames = 0;
  c.values.clear();
  try {
    bvh_to_smpl22(c, bandai_namco_map(), 20.f);
    FAIL() << "an empty motion was converted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where().file, c.source);
    EXPECT_NE(std::string(e.what()).find("no motion"), std::string::npos) << e.what();
  }
  EXPECT_NE(c.source.find("dataset-2_walk_normal_001.bvh"), std::string::npos);
}

TEST(Retarget, MapErrors) {
  try {
    parse_retarget_map("name: x\nunits_per_metre: 100\njoints:\n  pelvs: Hips\n", "m.yaml");
    FAIL();
  } catch (const Error& e) {
    std::string s = e.what();
    EXPECT_NE(s.find("m.yaml:4"), std::string::npos) << s;
    EXPECT_NE(s.find("pelvis"), std::string::npos) << s;  // suggestion
  }
  EXPECT_THROW(parse_retarget_map("units_per_metre: -1\njoints: {}\n", "m.yaml"), Error);
  EXPECT_THROW(parse_retarget_map("joints: {pelvis: Hips}\n", "m.yaml"), Error);  // missing joints
  RetargetMap m = bandai_namco_map();
  Skeleton empty;
  EXPECT_THROW(apply_retarget(m, empty, JointPositions::zeros(1, 0)), Error);
}

TEST(Retarget, ShippedMapEqualsBuiltIn) {
  RetargetMap a = read_retarget_map(std::filesystem::path(MASKCTL_SOURCE_DIR) / "models/retarget/bandai_namco.yaml");
  const RetargetMap& b = bandai_namco_map();
  for (int j = 0; j < 22; ++j) EXPECT_EQ(a.joints[size_t(j)].a, b.joints[size_t(j)].a);
  EXPECT_EQ(b.joints[9].b, "Neck");
}
