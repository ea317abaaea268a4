// Built-in retarget maps for the rigs users bring: BVH files written here in each rig's layout
// (its names, a namespace prefix, channel orders, units, up axis, missing joints) from known
// SMPL-22 joints, converted back without --map and compared with those joints. Every joint has
// position channels and zero rotations, so any joint positions are exact in the file.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <fstream>
#include <functional>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/bvh_to_smpl.hpp"
#include "maskctl/skeleton/retarget.hpp"
#include "test_util.hpp"

using namespace maskctl;
namespace sj = smpl22;
using Eigen::Vector3d;

namespace {

struct RigJoint {
  std::string name;
  std::string parent;                               // "" for the root
  std::function<Vector3d(const JointPositions&, int)> at;  // where it sits, metres, Y up
  bool end_site = false;
};

Vector3d J(const JointPositions& p, int t, int j) { return Vector3d(p.at(t, j)[0], p.at(t, j)[1], p.at(t, j)[2]); }
std::function<Vector3d(const JointPositions&, int)> smpl(int j) {
  return [j](const JointPositions& p, int t) { return J(p, t, j); };
}
std::function<Vector3d(const JointPositions&, int)> blend(int a, int b, double w) {
  return [=](const JointPositions& p, int t) { return Vector3d((1 - w) * J(p, t, a) + w * J(p, t, b)); };
}

// Writes the rig as BVH: units per metre, Z up or Y up, a rotation channel order.
std::string rig_bvh(const std::vector<RigJoint>& rig, const JointPositions& p, double units, bool z_up, const std::string& rot_order) {
  auto file_xyz = [&](Vector3d v) {
    v *= units;
    return z_up ? Vector3d(v.x(), -v.z(), v.y()) : v;  // Y-up (x, y, z) written Z-up
  };
  auto index = [&](const std::string& n) {
    for (size_t i = 0; i < rig.size(); ++i)
      if (rig[i].name == n) return int(i);
    return -1;
  };
  std::ostringstream h;
  std::vector<int> order;  // MOTION values follow the hierarchy's depth-first order
  std::function<void(int, int)> write = [&](int i, int depth) {
    if (!rig[size_t(i)].end_site) order.push_back(i);
    const std::string ind(size_t(2 * depth), ' ');
    const RigJoint& r = rig[size_t(i)];
    const Vector3d off = file_xyz(r.at(p, 0) - (r.parent.empty() ? Vector3d::Zero() : rig[size_t(index(r.parent))].at(p, 0)));
    h << ind << (r.end_site ? "End Site" : (r.parent.empty() ? "ROOT " : "JOINT ") + r.name) << "\n" << ind << "{\n";
    h << ind << "  OFFSET " << off.x() << " " << off.y() << " " << off.z() << "\n";
    if (!r.end_site) {
      h << ind << "  CHANNELS 6 Xposition Yposition Zposition";
      for (char c : rot_order) h << " " << c << "rotation";
      h << "\n";
    }
    for (size_t k = 0; k < rig.size() && !r.end_site; ++k)
      if (rig[k].parent == r.name) write(int(k), depth + 1);
    h << ind << "}\n";
  };
  h << "HIERARCHY\n";
  write(0, 0);
  h << "MOTION\nFrames: " << p.frames << "\nFrame Time: " << 1.0 / p.fps << "\n";
  for (int t = 0; t < p.frames; ++t) {
    for (int i : order) {
      const RigJoint& r = rig[size_t(i)];
      const Vector3d local = file_xyz(r.at(p, t) - (r.parent.empty() ? Vector3d::Zero() : rig[size_t(index(r.parent))].at(p, t)));
      h << local.x() << " " << local.y() << " " << local.z() << " 0 0 0 ";
    }
    h << "\n";
  }
  return h.str();
}

std::vector<RigJoint> mixamo(const std::string& prefix) {
  auto n = [&](const char* s) { return prefix + s; };
  std::vector<RigJoint> r = {
      {n("Hips"), "", smpl(sj::kPelvis)},           {n("Spine"), n("Hips"), smpl(sj::kSpine1)},
      {n("Spine1"), n("Spine"), smpl(sj::kSpine2)}, {n("Spine2"), n("Spine1"), smpl(sj::kSpine3)},
      {n("Neck"), n("Spine2"), smpl(sj::kNeck)},    {n("Head"), n("Neck"), smpl(sj::kHead)},
      {"", n("Head"), blend(sj::kNeck, sj::kHead, 1.6), true},
  };
  for (const char* side : {"Left", "Right"}) {
    const bool l = side[0] == 'L';
    auto s = [&](const char* part) { return prefix + side + part; };
    r.push_back({s("Shoulder"), n("Spine2"), smpl(l ? sj::kLeftCollar : sj::kRightCollar)});
    r.push_back({s("Arm"), s("Shoulder"), smpl(l ? sj::kLeftShoulder : sj::kRightShoulder)});
    r.push_back({s("ForeArm"), s("Arm"), smpl(l ? sj::kLeftElbow : sj::kRightElbow)});
    r.push_back({s("Hand"), s("ForeArm"), smpl(l ? sj::kLeftWrist : sj::kRightWrist)});
    r.push_back({s("HandIndex1"), s("Hand"), blend(l ? sj::kLeftElbow : sj::kRightElbow, l ? sj::kLeftWrist : sj::kRightWrist, 1.3)});
    r.push_back({s("UpLeg"), n("Hips"), smpl(l ? sj::kLeftHip : sj::kRightHip)});
    r.push_back({s("Leg"), s("UpLeg"), smpl(l ? sj::kLeftKnee : sj::kRightKnee)});
    r.push_back({s("Foot"), s("Leg"), smpl(l ? sj::kLeftAnkle : sj::kRightAnkle)});
    r.push_back({s("ToeBase"), s("Foot"), smpl(l ? sj::kLeftFoot : sj::kRightFoot)});
  }
  return r;
}

std::vector<RigJoint> cmu() {
  std::vector<RigJoint> r = {
      {"Hips", "", smpl(sj::kPelvis)},         {"LowerBack", "Hips", smpl(sj::kPelvis)},
      {"Spine", "LowerBack", smpl(sj::kSpine1)}, {"Spine1", "Spine", smpl(sj::kSpine3)},
      {"Neck", "Spine1", blend(sj::kSpine3, sj::kNeck, 0.5)}, {"Neck1", "Neck", smpl(sj::kNeck)},
      {"Head", "Neck1", smpl(sj::kHead)},
  };
  for (const char* side : {"Left", "Right"}) {
    const bool l = side[0] == 'L';
    auto s = [&](const char* part) { return std::string(side) + part; };
    const std::string hip = l ? "LHipJoint" : "RHipJoint";
    r.push_back({hip, "Hips", smpl(sj::kPelvis)});
    r.push_back({s("UpLeg"), hip, smpl(l ? sj::kLeftHip : sj::kRightHip)});
    r.push_back({s("Leg"), s("UpLeg"), smpl(l ? sj::kLeftKnee : sj::kRightKnee)});
    r.push_back({s("Foot"), s("Leg"), smpl(l ? sj::kLeftAnkle : sj::kRightAnkle)});
    r.push_back({s("ToeBase"), s("Foot"), smpl(l ? sj::kLeftFoot : sj::kRightFoot)});
    r.push_back({s("Shoulder"), "Spine1", smpl(l ? sj::kLeftCollar : sj::kRightCollar)});
    r.push_back({s("Arm"), s("Shoulder"), smpl(l ? sj::kLeftShoulder : sj::kRightShoulder)});
    r.push_back({s("ForeArm"), s("Arm"), smpl(l ? sj::kLeftElbow : sj::kRightElbow)});
    r.push_back({s("Hand"), s("ForeArm"), smpl(l ? sj::kLeftWrist : sj::kRightWrist)});
  }
  return r;
}

// No toes: the ankle's End Site is where 70% of the way puts SMPL's foot joint.
std::vector<RigJoint> biovision() {
  std::vector<RigJoint> r = {
      {"Hips", "", smpl(sj::kPelvis)},      {"Chest", "Hips", smpl(sj::kSpine2)}, {"Chest2", "Chest", smpl(sj::kSpine3)},
      {"Neck", "Chest2", smpl(sj::kNeck)},  {"Head", "Neck", smpl(sj::kHead)},
  };
  for (const char* side : {"Left", "Right"}) {
    const bool l = side[0] == 'L';
    auto s = [&](const char* part) { return std::string(side) + part; };
    const int ankle = l ? sj::kLeftAnkle : sj::kRightAnkle, foot = l ? sj::kLeftFoot : sj::kRightFoot;
    r.push_back({s("Hip"), "Hips", smpl(l ? sj::kLeftHip : sj::kRightHip)});
    r.push_back({s("Knee"), s("Hip"), smpl(l ? sj::kLeftKnee : sj::kRightKnee)});
    r.push_back({s("Ankle"), s("Knee"), smpl(ankle)});
    r.push_back({"", s("Ankle"), blend(ankle, foot, 1 / 0.7), true});
    r.push_back({s("Collar"), "Chest2", smpl(l ? sj::kLeftCollar : sj::kRightCollar)});
    r.push_back({s("Shoulder"), s("Collar"), smpl(l ? sj::kLeftShoulder : sj::kRightShoulder)});
    r.push_back({s("Elbow"), s("Shoulder"), smpl(l ? sj::kLeftElbow : sj::kRightElbow)});
    r.push_back({s("Wrist"), s("Elbow"), smpl(l ? sj::kLeftWrist : sj::kRightWrist)});
  }
  return r;
}

// Converts the rig's file without --map; returns the joints and the report.
JointPositions convert(const std::string& text, const std::string& name, RetargetReport& rep) {
  const auto path = test::temp_dir("rig") / (name + ".bvh");
  std::ofstream(path) << text;
  return bvh_file_to_smpl22(path, 20.f, &rep);
}

double worst_over(const JointPositions& a, const JointPositions& b, const std::vector<int>& joints, int frames) {
  double w = 0;
  for (int t = 0; t < frames; ++t)
    for (int j : joints) w = std::max(w, (J(a, t, j) - J(b, t, j)).norm());
  return w;
}
std::vector<int> all_but(std::initializer_list<int> skip) {
  std::vector<int> v;
  for (int j = 0; j < 22; ++j)
    if (std::find(skip.begin(), skip.end(), j) == skip.end()) v.push_back(j);
  return v;
}

}  // namespace

TEST(RigMaps, MixamoWithAndWithoutPrefixInCentimetresOrMetres) {
  const JointPositions p = test::synthetic_turn(30, 1.0);
  for (const std::string prefix : {"mixamorig:", "", "Armature|mixamorig1:"})
    for (double units : {100.0, 1.0}) {
      RetargetReport rep;
      const JointPositions back = convert(rig_bvh(mixamo(prefix), p, units, false, "ZXY"), "mixamo", rep);
      EXPECT_EQ(rep.map, "mixamo") << prefix;
      EXPECT_DOUBLE_EQ(rep.units_per_metre, units) << prefix;
      EXPECT_TRUE(rep.warnings.empty());
      EXPECT_LT(worst_over(back, p, all_but({}), p.frames), 1e-4) << prefix << " " << units;
    }
}

TEST(RigMaps, CmuInAsfUnitsXyzChannels) {
  const JointPositions p = test::synthetic_turn(30, 1.0);
  RetargetReport rep;
  const JointPositions back = convert(rig_bvh(cmu(), p, 17.7165, false, "XYZ"), "cmu", rep);
  EXPECT_EQ(rep.map, "cmu");
  EXPECT_NEAR(rep.units_per_metre, 17.7165, 1e-9);
  EXPECT_LT(worst_over(back, p, all_but({sj::kSpine2}), p.frames), 1e-4);
  EXPECT_LT(worst_over(back, p, {sj::kSpine2}, p.frames), 0.05);  // halfway between Spine and Spine1
}

TEST(RigMaps, BiovisionZUpWithoutToesSaysHowTheyAreFilled) {
  const JointPositions p = test::synthetic_turn(30, 1.0);
  RetargetReport rep;
  const JointPositions back = convert(rig_bvh(biovision(), p, 100, true, "ZXY"), "bvh_classic", rep);
  EXPECT_EQ(rep.map, "biovision");
  EXPECT_EQ(rep.up_axis, 'z');
  EXPECT_TRUE(rep.up_detected);
  ASSERT_FALSE(rep.notes.empty());
  EXPECT_NE(rep.notes[1].find("End Site"), std::string::npos);
  EXPECT_LT(worst_over(back, p, all_but({sj::kSpine1, sj::kLeftFoot, sj::kRightFoot}), p.frames), 1e-4);
  // The End Site is an offset, fixed in the file: on the first frame the toes are exact.
  EXPECT_LT(worst_over(back, p, {sj::kLeftFoot, sj::kRightFoot}, 1), 1e-4);
  EXPECT_LT(worst_over(back, p, {sj::kSpine1}, p.frames), 0.06);
}

TEST(RigMaps, ChoosingTheWrongUnitsWarnsWithTheLikelyOne) {
  const JointPositions p = test::synthetic_turn(10, 0.2);
  const auto path = test::temp_dir("rig_units") / "metres.bvh";
  std::ofstream(path) << rig_bvh(mixamo("mixamorig:"), p, 1.0, false, "ZXY");
  RetargetMap m = builtin_maps()[2];  // mixamo, but stated in centimetres
  ASSERT_EQ(m.name, "mixamo");
  m.auto_units = false;
  m.units_per_metre = 100;
  RetargetReport rep;
  bvh_file_to_smpl22(path, m, 20.f, &rep);
  ASSERT_EQ(rep.warnings.size(), 1u);
  EXPECT_NE(rep.warnings[0].find("likely in metres"), std::string::npos) << rep.warnings[0];
}

TEST(RigMaps, AForeignRigGetsOneHelpfulError) {
  const JointPositions p = test::synthetic_turn(5, 0.1);
  std::vector<RigJoint> bip = {{"Bip01", "", smpl(sj::kPelvis)}, {"Bip01 Pelvis", "Bip01", smpl(sj::kPelvis)},
                               {"Bip01 Spine", "Bip01 Pelvis", smpl(sj::kSpine1)}, {"Bip01 Head", "Bip01 Spine", smpl(sj::kHead)}};
  const auto path = test::temp_dir("rig_foreign") / "biped.bvh";
  std::ofstream(path) << rig_bvh(bip, p, 100, false, "ZXY");
  try {
    bvh_file_to_smpl22(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("biped.bvh"), std::string::npos) << w;
    EXPECT_NE(w.find("root 'Bip01'"), std::string::npos) << w;
    EXPECT_NE(w.find("'Bip01 Pelvis'"), std::string::npos) << w;
    EXPECT_NE(w.find("Closest: '"), std::string::npos) << w;
    EXPECT_NE(w.find("docs/retarget.md"), std::string::npos) << w;
  }
}

// docs/retarget.md's user map, taken from the page itself, on a 3ds Max Biped layout (names with
// spaces, centimetres, Z up): the page's example works as shown.
TEST(RigMaps, TheDocumentedUserMapConvertsABipedFile) {
  std::ifstream doc(std::filesystem::path(MASKCTL_SOURCE_DIR) / "docs" / "retarget.md");
  std::stringstream ss;
  ss << doc.rdbuf();
  const std::string page = ss.str();
  const size_t a = page.find("```yaml\n# biped.yaml");
  ASSERT_NE(a, std::string::npos);
  const size_t b = page.find("```", a + 7);
  const std::string yaml = page.substr(a + 8, b - a - 8);
  const RetargetMap map = parse_retarget_map(yaml, "docs/retarget.md");
  const JointPositions p = test::synthetic_turn(20, 0.8);
  std::vector<RigJoint> rig = {
      {"Bip01 Pelvis", "", smpl(sj::kPelvis)},
      {"Bip01 Spine", "Bip01 Pelvis", smpl(sj::kSpine1)},
      {"Bip01 Spine1", "Bip01 Spine", smpl(sj::kSpine2)},
      {"Bip01 Spine2", "Bip01 Spine1", blend(sj::kNeck, sj::kSpine3, 2.0)},  // spine3 halfway to the neck
      {"Bip01 Neck", "Bip01 Spine2", smpl(sj::kNeck)},
      {"Bip01 Head", "Bip01 Neck", smpl(sj::kHead)},
  };
  for (const char* side : {"L", "R"}) {
    const bool l = side[0] == 'L';
    auto s = [&](const char* part) { return std::string("Bip01 ") + side + " " + part; };
    rig.push_back({s("Thigh"), "Bip01 Pelvis", smpl(l ? sj::kLeftHip : sj::kRightHip)});
    rig.push_back({s("Calf"), s("Thigh"), smpl(l ? sj::kLeftKnee : sj::kRightKnee)});
    rig.push_back({s("Foot"), s("Calf"), smpl(l ? sj::kLeftAnkle : sj::kRightAnkle)});
    rig.push_back({s("Toe0"), s("Foot"), smpl(l ? sj::kLeftFoot : sj::kRightFoot)});
    rig.push_back({s("Clavicle"), "Bip01 Spine2", smpl(l ? sj::kLeftCollar : sj::kRightCollar)});
    rig.push_back({s("UpperArm"), s("Clavicle"), smpl(l ? sj::kLeftShoulder : sj::kRightShoulder)});
    rig.push_back({s("Forearm"), s("UpperArm"), smpl(l ? sj::kLeftElbow : sj::kRightElbow)});
    rig.push_back({s("Hand"), s("Forearm"), smpl(l ? sj::kLeftWrist : sj::kRightWrist)});
  }
  const auto path = test::temp_dir("rig_biped") / "biped.bvh";
  std::ofstream(path) << rig_bvh(rig, p, 100, true, "ZXY");
  EXPECT_THROW(bvh_file_to_smpl22(path), Error);  // no built-in map fits
  RetargetReport rep;
  const JointPositions back = bvh_file_to_smpl22(path, map, 20.f, &rep);
  EXPECT_EQ(rep.up_axis, 'z');
  EXPECT_DOUBLE_EQ(rep.units_per_metre, 100.0);
  EXPECT_LT(worst_over(back, p, all_but({}), p.frames), 1e-4);
}

TEST(RigMaps, EveryShippedMapParsesAndNamesAreMatchedWithoutCaseOrPrefix) {
  EXPECT_GE(builtin_maps().size(), 6u);
  Skeleton sk;
  sk.joints.push_back({"Character1:HIPS", -1, {0, 0, 0}, {}, false});
  sk.joints.push_back({"rig|LeftUpLeg", 0, {0, 0, 0}, {}, false});
  EXPECT_EQ(find_source_joint(sk, "Hips"), 0);
  EXPECT_EQ(find_source_joint(sk, "leftupleg"), 1);
  EXPECT_EQ(find_source_joint(sk, "LeftLeg"), -1);
}
