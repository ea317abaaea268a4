#include <gtest/gtest.h>

#include "maskctl/core/error.hpp"
#include "maskctl/features/humanml3d.hpp"
#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/forward_kinematics.hpp"
#include "maskctl/skeleton/motion_export.hpp"
#include "maskctl/skeleton/smpl_bvh.hpp"
#include "test_util.hpp"

using namespace maskctl;

// BVH -> own reader -> FK, back in metres on the 22 SMPL joints.
static JointPositions reload(const JointPositions& p) {
  BvhClip c = parse_bvh(format_bvh(smpl_positions_to_bvh(p)), "export.bvh");
  JointPositions all = forward_kinematics(c);
  JointPositions out = JointPositions::zeros(all.frames, 22, all.fps);
  for (int t = 0; t < all.frames; ++t)
    for (int j = 0; j < 22; ++j)
      for (int k = 0; k < 3; ++k) out.at(t, j)[k] = all.at(t, c.skeleton.find(std::string(smpl22::kNames[size_t(j)])))[k] / 100.f;
  return out;
}

static double max_channel_jump(const BvhClip& c) {
  int nch = c.skeleton.channel_count();
  double worst = 0;
  for (int f = 1; f < c.frames; ++f)
    for (int k = 3; k < nch; ++k) worst = std::max(worst, std::abs(c.values[size_t(f * nch + k)] - c.values[size_t((f - 1) * nch + k)]));
  return worst;
}

TEST(SmplBvh, HalfTurnRoundTripWithoutFlips) {
  JointPositions p = test::synthetic_turn(120, M_PI);
  JointPositions back = reload(p);
  EXPECT_LT(test::max_abs_diff(back, p), 1e-3);
  BvhClip c = smpl_positions_to_bvh(p);
  // The root yaw sweeps 180 degrees smoothly: no channel jumps by more than 15 degrees a frame.
  EXPECT_LT(max_channel_jump(c), 15.0);
  // Two full turns: Euler angles keep going past 180 instead of wrapping.
  BvhClip c2 = smpl_positions_to_bvh(test::synthetic_turn(240, 4 * M_PI));
  EXPECT_LT(max_channel_jump(c2), 15.0);
}

TEST(SmplBvh, RealClipRoundTrip) {
  auto dir = test::sample_dir();
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no data";
  for (const char* clip : {"dataset-2_walk-turn-right_normal_001.bvh", "dataset-1_dance-short_normal_001.bvh"}) {
    // At the source's 30 fps the bones are rigid (20 fps interpolation shortens chords a little).
    JointPositions p = bvh_file_to_smpl22(dir / clip, bandai_namco_map(), 30.f);
    EXPECT_LT(test::max_abs_diff(reload(p), p), 1e-3) << clip;
  }
}

TEST(SmplBvh, ExportWritesAllThreeFiles) {
  auto dir = test::temp_dir("export");
  JointPositions p = test::synthetic_turn(40, 1.0);
  auto paths = export_motion(dir / "m", p, {{"prompt", "a person walks"}});
  JointPositions n = read_joints_npy(paths.npy);
  EXPECT_EQ(test::max_abs_diff(n, p), 0.0);
  EXPECT_NO_THROW(read_bvh(paths.bvh));
  EXPECT_TRUE(std::filesystem::exists(paths.json));
  // A stem that names a folder would write the hidden files .npy, .bvh and .json in it.
  auto empty = test::temp_dir("export_folder");
  EXPECT_THROW(export_motion(empty / "", p), Error);
  EXPECT_TRUE(std::filesystem::is_empty(empty));
}
