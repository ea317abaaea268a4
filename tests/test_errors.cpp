// The catalogue of bad inputs behind docs/errors.md: every case must raise maskctl::Error whose
// message names the file and contains the expected words (the line, key, expected value ...).
// With MASKCTL_ERRORS_DOC=PATH the test also writes the table of the exact messages to PATH
// (tools/make_errors_doc.sh), so the document can never drift from what maskctl prints.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>

#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"
#include "maskctl/data/dataset_file.hpp"
#include "maskctl/data/humanml3d_source.hpp"
#include "maskctl/skeleton/bvh.hpp"
#include "maskctl/skeleton/retarget.hpp"
#ifdef MASKCTL_TEST_GEOMETRY
#include "maskctl/goals/goal_spec.hpp"
#include "maskctl/scene/mesh_io.hpp"
#include "maskctl/scene/scene_file.hpp"
#endif
#include "test_util.hpp"

using namespace maskctl;

namespace {

struct Case {
  std::string reader, what;
  std::function<void()> run;
  std::vector<std::string> expect;  // substrings of the message
};

const std::string kBvhHead =
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  End Site\n  {\n    OFFSET 0 10 0\n  }\n}\n";

std::string npy_bytes(const std::string& header_dict, size_t payload) {
  std::string h = header_dict;
  while ((10 + h.size() + 1) % 64) h += ' ';
  h += '\n';
  std::string b = "\x93NUMPY";
  b += char(1);
  b += char(0);
  b += char(h.size() & 0xff);
  b += char(h.size() >> 8);
  return b + h + std::string(payload, '\0');
}

std::filesystem::path write_file(const std::string& name, const std::string& text) {
  static auto dir = test::temp_dir("errors");
  auto p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::vector<Case> cases() {
  std::vector<Case> c;
  auto bvh = [&](std::string what, std::string text, std::vector<std::string> expect) {
    c.push_back({"BVH", what, [text] { parse_bvh(text, "clip.bvh"); }, expect});
  };
  bvh("empty file", "", {"clip.bvh", "HIERARCHY"});
  bvh("missing HIERARCHY keyword", "ROOT Hips\n{\n}\n", {"clip.bvh:1", "HIERARCHY"});
  bvh("channel count out of range", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 9 Xposition\n}\n", {"clip.bvh:5", "channel count must be an integer in 0..6, found 9"});
  bvh("unknown channel name", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 1 Wrotation\n}\n", {"clip.bvh:5", "Wrotation"});
  bvh("joint without OFFSET", "HIERARCHY\nROOT Hips\n{\n CHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n", {"clip.bvh", "has no OFFSET"});
  bvh("malformed number in OFFSET", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 x 0\n}\n", {"clip.bvh:4", "expected an OFFSET coordinate", "'x'"});
  bvh("non-finite value", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 nan 0\n}\n", {"clip.bvh:4", "non-finite"});
  bvh("value too large for single precision", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 1e300 0\n}\n", {"clip.bvh:4", "out of range", "an OFFSET coordinate"});
  bvh("negative frame count", kBvhHead + "MOTION\nFrames: -3\nFrame Time: 0.0333\n", {"clip.bvh:12", "non-negative integer"});
  bvh("frame count over the limit", kBvhHead + "MOTION\nFrames: 99999999999\nFrame Time: 0.0333\n", {"clip.bvh:12", "exceeds the limit"});
  bvh("zero frame time", kBvhHead + "MOTION\nFrames: 1\nFrame Time: 0\n0 0 0 0 0 0\n", {"clip.bvh", "frame time must be in [0.001, 10]"});
  bvh("truncated motion data", kBvhHead + "MOTION\nFrames: 2\nFrame Time: 0.0333\n0 0 0 0 0 0\n1 2 3\n", {"clip.bvh:13", "cannot fit", "truncated"});
  bvh("missing closing brace", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 0\n", {"clip.bvh", "end of file"});
  c.push_back({"BVH", "file not found", [] { read_bvh("/nonexistent/clip.bvh"); }, {"/nonexistent/clip.bvh"}});

  auto npy = [&](std::string what, std::string bytes, std::vector<std::string> expect) {
    c.push_back({"npy", what, [bytes] { parse_npy(bytes, "joints.npy"); }, expect});
  };
  npy("not an npy file", "hello world", {"joints.npy", "magic"});
  npy("integer dtype", npy_bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (2, 3), }", 48), {"joints.npy", "descr", "'<i8'"});
  npy("a `fortran_order` that is neither True nor False", npy_bytes("{'descr': '<f4', 'fortran_order': 1, 'shape': (2, 3), }", 24),
      {"joints.npy", "fortran_order", "True or False"});
  npy("negative dimension", npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (-2, 3), }", 24), {"joints.npy", "shape", "non-negative"});
  npy("payload shorter than the shape", npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (200, 22, 3), }", 24), {"joints.npy", "elements, shape needs"});
  npy("huge shape (allocation bomb)", npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (100000000000, 22, 3), }", 8), {"joints.npy", "limit"});
  npy("header without shape", npy_bytes("{'descr': '<f4', 'fortran_order': False, }", 0), {"joints.npy", "shape"});

  auto hml = [&](std::string what, std::string text, std::vector<std::string> expect) {
    c.push_back({"HumanML3D caption", what, [text] { data::parse_caption_lines(text, "texts/000001.txt"); }, expect});
  };
  hml("line with too few fields", "a man walks#a/DET man/NOUN\n", {"texts/000001.txt:1"});
  hml("start time not a number", "a man walks#a/DET#zero#1.0\n", {"texts/000001.txt:1"});
  hml("end before start", "a man walks#a/DET#3.0#1.0\n", {"texts/000001.txt:1"});
  c.push_back({"HumanML3D split", "name with a path separator", [] { data::parse_split_file("000001\n../etc/passwd\n", "train.txt"); }, {"train.txt:2"}});

  auto rmap = [&](std::string what, std::string text, std::vector<std::string> expect) {
    c.push_back({"retarget map", what, [text] { parse_retarget_map(text, "map.yaml"); }, expect});
  };
  rmap("not YAML", "joints: [unclosed", {"map.yaml"});
  rmap("unknown top-level key (suggestion)", "units_per_metr: 100\nup_axis: y\njoints: {}\n", {"map.yaml:1", "units_per_metr", "units_per_metre"});
  rmap("unknown SMPL joint (suggestion)", "units_per_metre: 100\nup_axis: y\njoints:\n  pelvs: Hips\n", {"map.yaml:4", "pelvs", "pelvis"});
  rmap("bad up axis", "units_per_metre: 100\nup_axis: w\njoints: {}\n", {"map.yaml:2", "up_axis must be 'y', 'z' or 'auto'"});
  rmap("zero unit scale", "units_per_metre: 0\nup_axis: y\njoints: {}\n", {"map.yaml:1", "units_per_metre must be > 0"});
  rmap("SMPL joint without a source", "units_per_metre: 100\nup_axis: y\njoints:\n  spine3: {between: [Chest, Neck], t: 0.5}\n", {"map.yaml:4", "no source given for SMPL joint 'pelvis'"});

  auto ds = [&](std::string what, std::string bytes, std::vector<std::string> expect) {
    c.push_back({"dataset file", what, [bytes] { data::parse_dataset(bytes, "dataset.bin"); }, expect});
  };
  ds("not a dataset", "GARBAGE-GARBAGE-GARBAGE", {"dataset.bin"});
  ds("truncated header", "MSKCTLDS", {"dataset.bin"});

#ifdef MASKCTL_TEST_GEOMETRY
  auto goals = [&](std::string what, std::string text, std::vector<std::string> expect) {
    c.push_back({"goal spec", what, [text] { goals::parse_goal_spec(text, "goals.yaml"); }, expect});
  };
  const std::string top = "prompt: walk\nlength: 100\ngoals:\n";
  goals("unknown top-level key (suggestion)", "promt: walk\nlength: 100\n", {"goals.yaml:1:1", "promt", "prompt"});
  goals("unknown goal type (suggestion)", top + "  - type: waypiont\n", {"goals.yaml:4", "waypiont", "waypoint"});
  goals("unknown goal key (suggestion)", top + "  - type: waypoint\n    positon: [0, 0, 0]\n    frame: 3\n", {"goals.yaml:5", "positon", "position"});
  goals("unknown joint name (suggestion)", top + "  - type: head_height\n    joint: haed\n    op: '='\n    value: 1\n    frame: 1\n", {"goals.yaml:5", "haed", "head"});
  goals("wrong type for a number", top + "  - type: head_height\n    op: '='\n    value: tall\n    frame: 1\n", {"goals.yaml:6", "value"});
  goals("non-finite number", top + "  - type: head_height\n    op: '='\n    value: .nan\n    frame: 1\n", {"goals.yaml:6", "value"});
  goals("frame beyond the motion length", top + "  - type: waypoint\n    position: [0, 0, 0]\n    frame: 500\n", {"goals.yaml:6", "500"});
  goals("bad comparison operator", top + "  - type: head_height\n    op: '<'\n    value: 1\n    frame: 1\n", {"goals.yaml:5", "op must be"});
  goals("length out of range", "length: 1\n", {"goals.yaml:1", "length must be"});
  goals("box max below min", top + "  - type: region\n    box: {min: [1, 0, 1], max: [0, 2, 0]}\n", {"goals.yaml:5", "max is below min"});
  goals("polygon with two vertices", top + "  - type: region\n    polygon: [[0, 0], [1, 1]]\n", {"goals.yaml:5", "at least 3"});
  goals("polygon whose edges cross (a bow tie)", top + "  - type: region\n    polygon: [[0, 0], [1, 1], [1, 0], [0, 1]]\n", {"goals.yaml:5", "cross or touch"});
  goals("a key given twice", top + "  - type: waypoint\n    type: region\n    position: [0, 0, 0]\n    frame: 1\n", {"goals.yaml:5", "'type' is given twice"});
  goals("two time windows", top + "  - type: waypoint\n    position: [0, 0, 0]\n    frame: 1\n    time: 2\n", {"goals.yaml:7", "not both 'frame' and 'time'"});
  goals("trajectory file missing", top + "  - type: trajectory\n    file: nowhere.csv\n", {"goals.yaml:5", "not found"});
  goals("negative weight", top + "  - type: waypoint\n    position: [0, 0, 0]\n    frame: 1\n    weight: -1\n", {"goals.yaml:7", "weight must be >= 0"});
  goals("waypoint without a time", top + "  - type: waypoint\n    position: [0, 0, 0]\n", {"goals.yaml:4", "frames"});
  goals("missing scene file", "scene: nowhere.yaml\nlength: 100\ngoals: []\n", {"nowhere.yaml"});
  c.push_back({"command line", "--arrive beyond a sprinter's reach (centimetres given as metres)", [] {
                 goals::GoalSpec spec;
                 spec.length = 60;
                 goals::QuickGoals q;
                 q.arrive = true;
                 q.arrive_xz = {0, 300};
                 goals::add_quick_goals(spec, q);
               },
               {"--arrive 0,300", "300 m", "2.95 s"}});

  auto scn = [&](std::string what, std::string text, std::vector<std::string> expect) {
    c.push_back({"scene file", what, [text] { scene::parse_scene(text, "/tmp/room.yaml"); }, expect});
  };
  scn("unknown key (suggestion)", "voxle: 0.02\nobjects: []\n", {"room.yaml:1", "voxle", "voxel"});
  scn("missing mesh file", "objects:\n  - mesh: nowhere.obj\n", {"nowhere.obj"});
  scn("negative voxel size", "voxel: -0.1\nobjects: []\n", {"room.yaml:1", "voxel"});
  scn("unknown sign method", "sign: magic\nobjects: []\n", {"room.yaml:1", "sign"});
  scn("a key given twice", "voxel: 0.02\nvoxel: 0.04\nobjects: []\n", {"room.yaml:2", "'voxel' is given twice"});
  scn("a billion sphere segments (a 12 GB mesh)", "objects:\n  - sphere: {radius: 1, segments: 1000000000}\n", {"room.yaml:2", "'segments' must be an integer in 3..1024"});
  scn("a scale with a zero", "objects:\n  - box: {size: [1, 1, 1]}\n    scale: [1, 0, 1]\n", {"room.yaml:3", "must not be 0"});
  scn("rotate_y and rotate", "objects:\n  - box: {size: [1, 1, 1]}\n    rotate_y: 10\n    rotate: [0, 20, 0]\n", {"room.yaml:4", "not both"});
  scn("voxel coarser than a limb", "voxel: 2\nobjects: []\n", {"room.yaml:1", "at most 0.5 m"});
  scn("negative padding", "padding: -1\nobjects: []\n", {"room.yaml:1", "'padding' must be >= 0"});
  scn("box with two sizes", "objects:\n  - box: {size: [1, 2]}\n", {"room.yaml:2", "size"});

  auto mesh = [&](std::string what, std::string name, std::string text, std::vector<std::string> expect) {
    c.push_back({"mesh", what, [name, text] { scene::read_mesh(write_file(name, text)); }, expect});
  };
  mesh("unsupported extension", "chair.fbx", "x", {"chair.fbx", "unsupported mesh format"});
  mesh("OFF vertex count beyond the file", "bomb.off", "OFF\n99999999 1 0\n0 0 0\n", {"bomb.off", "vertex count"});
  mesh("OFF face with a corrupt corner count", "corners.off",
       "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n018888888888888 0 1 2\n" + std::string(64, ' '), {"corners.off:6", "corner count in 3..3"});
  mesh("OBJ face corner without a vertex index", "corner.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf /1 2 3\n", {"corner.obj:4", "'/1'", "vertex index in 1..3"});
  mesh("OBJ face index past the vertices", "past.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", {"past.obj:4", "'7'"});
  mesh("PLY face count beyond the file", "bomb.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nelement face 999999999\nend_header\n", {"bomb.ply", "face count"});
  mesh("binary STL with a wrong triangle count", "short.stl", std::string(80, 'x') + std::string("\x10\x00\x00\x00", 4), {"short.stl", "binary STL claims 16 triangles"});
  mesh("OBJ with no faces", "empty.obj", "v 0 0 0\nv 1 0 0\n", {"empty.obj"});
  c.push_back({"mesh", "file not found", [] { scene::read_mesh("/nonexistent/table.obj"); }, {"/nonexistent/table.obj", "not found"}});
#endif
  return c;
}

std::string escape_md(std::string s) {
  std::string o;
  for (char ch : s) {
    if (ch == '|') o += "\\|";
    else if (ch == '\n') o += " ";
    else o += ch;
  }
  return o;
}

}  // namespace

TEST(ErrorCatalogue, EveryBadInputGivesAnErrorNamingTheFileAndTheProblem) {
  auto all = cases();
  std::vector<std::string> rows;
  for (const auto& k : all) {
    std::string msg;
    try {
      k.run();
      ADD_FAILURE() << k.reader << " / " << k.what << ": no error";
      continue;
    } catch (const Error& e) {
      msg = e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << k.reader << " / " << k.what << ": not a maskctl::Error: " << e.what();
      continue;
    }
    for (const auto& s : k.expect)
      EXPECT_NE(msg.find(s), std::string::npos) << k.reader << " / " << k.what << ": '" << s << "' missing from: " << msg;
    rows.push_back("| " + k.reader + " | " + k.what + " | `" + escape_md(msg) + "` |");
  }
  EXPECT_GE(all.size(), 40u);
  if (const char* out = std::getenv("MASKCTL_ERRORS_DOC")) {
    std::ofstream f(out);
    f << "# Errors a person can act on\n\n"
      << "Every class of bad input tried against maskctl's readers, and the exact message it prints\n"
      << "(the CLI prints it verbatim after `maskctl: error:` and exits with status 2). Each row is a case in\n"
      << "tests/test_errors.cpp (`ErrorCatalogue`), which checks that the message names the file and\n"
      << "the line, column or key, and what was expected; this table is written by that test\n"
      << "(`tools/make_errors_doc.sh`), so it cannot drift from what the code says.\n\n"
      << "| reader | bad input | message |\n| --- | --- | --- |\n";
    for (const auto& r : rows) f << r << "\n";
  }
}
