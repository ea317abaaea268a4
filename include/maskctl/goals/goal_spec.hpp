#pragma once
// YAML goal specs (docs/goals.md): what the body must do, compiled against a motion length.
// Every error carries file, line and column; unknown keys and joint names get a suggestion.
#include <array>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace maskctl::goals {

enum class GoalType {
  kObstacle, kRegionBox, kRegionPolygon, kJointHeight, kUnderCeiling, kWaypoint, kTrajectory, kGroundContact,
  // Physical goals (goals/physical.hpp): no scene needed.
  kFootSkating, kSelfCollision, kSpeedLimit, kAccelerationLimit
};
enum class Compare { kLessEqual, kGreaterEqual, kEqual };

const char* type_name(GoalType t);

struct Goal {
  GoalType type = GoalType::kWaypoint;
  std::string name;
  double weight = 1.0;
  double tolerance = 0.05;       // pass when error <= tolerance (see docs/goals.md per type)
  std::vector<int> joints;       // SMPL-22 indices
  std::vector<int> frames;       // resolved, sorted, in [0, length)
  // joint height
  Compare op = Compare::kEqual;
  double value = 0;
  // obstacle / ceiling / self-collision
  double margin = 0.0;
  // foot skating: a foot below this height above the floor (in both frames of a step) is in contact
  double contact_height = 0.05;
  bool capsules = false;
  // region
  std::array<double, 3> box_min{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity()};
  std::array<double, 3> box_max{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::infinity()};
  std::vector<std::array<double, 2>> polygon;  // x, z (counter-clockwise or not)
  // waypoint / trajectory: one target per entry of `frames` (size 1 for a waypoint)
  std::vector<std::array<double, 3>> targets;
  std::array<bool, 3> axes{true, true, true};  // which coordinates are constrained (y: null = free)
};

struct GoalSpec {
  std::filesystem::path file;
  std::filesystem::path scene;  // empty: no scene
  std::string prompt;
  int length = 0;               // frames at 20 fps
  std::vector<Goal> goals;
  bool needs_scene() const;
};

struct GoalLimits {
  size_t max_goals = 10000;
  size_t max_list = 100000;     // polygon vertices, trajectory points, frame lists
};

// Goals asked for on a command line, without a YAML file (`maskctl generate --avoid --arrive X,Z`).
struct QuickGoals {
  bool avoid = false;          // the whole body (capsules) clear of the scene, every frame
  double avoid_margin = 0.02;  // m
  bool arrive = false;         // the pelvis at `arrive_xz` on the last frame (height free)
  std::array<double, 2> arrive_xz{0, 0};
  double arrive_tolerance = 0.2;  // m
  bool physical = false;       // feet that do not skate and no self-collision, every frame
};
// Appends them to `spec` (its length must be set): the same goals as the YAML
//   {name: avoid_scene, type: obstacle, capsules: true, margin: M, frames: all} and
//   {name: arrive, type: waypoint, joint: pelvis, frame: last, position: [X, null, Z], tolerance: T},
//   {name: planted_feet, type: foot_skating} and {name: no_self_collision, type: self_collision}.
void add_quick_goals(GoalSpec& spec, const QuickGoals& quick);

// `length_override` > 0 replaces the spec's length (frame keywords resolve against it).
GoalSpec read_goal_spec(const std::filesystem::path& path, int length_override = 0, const GoalLimits& lim = {});
GoalSpec parse_goal_spec(const std::string& yaml_text, const std::filesystem::path& path, int length_override = 0,
                         const GoalLimits& lim = {});

}  // namespace maskctl::goals
