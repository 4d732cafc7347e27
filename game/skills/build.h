// The seed's build mode (V.B): blocks lie scattered on the table; the fixed
// top-down camera finds them from its rendered picture (engine/vision, never
// from ground truth); the stacker picks each one with the suction cup and
// builds the tower on the pedestal, three per level, crosswise, the levels
// spaced by the block height. After every placement the camera looks again.
//
// Like a Turn, the build runs on a phase machine (game/skills/phase_runner.h)
// advanced once per physics step: before_step feeds the servos, the caller
// steps the world, after_step reads the measurements and moves on. Every
// failure ends it with a typed reason. What the camera sees comes from the
// perception passed in (game/skills/camera_perception.h renders and detects).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/physics/world.h"
#include "engine/vision/block_detector.h"
#include "game/skills/perception.h"
#include "game/skills/phase_runner.h"
#include "game/skills/skill_planner.h"
#include "game/tower_rules.h"

namespace jenga::game {

struct BuildDef {
  int blocks = 24;  // 24 (the seed's scene) or 54 (a standard tower)
  // m between the blocks of a built level: the camera places a block within
  // about a millimetre, so the builder leaves room for that beside each block
  double lateral_gap = 0.002;
  double hover = 0.03;            // m above a grip or place pose before descending
  double cartesian_speed = 0.08;  // m/s for descents and lifts
  double standoff = 0.0005;       // m the cup stops above the top face
  double place_drop = 0.002;      // m above the slot the block is released
  double grip_timeout = 0.5;      // s to wait for the grip
  double release_wait = 0.2;      // s with the suction off before rising
  double settle_max = 1.0;        // s after a placement for the tower to come to rest
  // detections this close to the tower axis are the tower itself, not blocks to pick
  double tower_zone = 0.09;       // m
  // the pick is chosen with the carry in view: first a block that can be
  // picked with a cup roll from which it can be placed, and the arm, with the
  // block in the cup after the lift, clear of itself (off: the nearest block
  // with any roll, the lift checked without the block; sessions recorded
  // before the field replay with it off)
  bool pick_for_carry = true;
};

enum class BuildPhase {
  kDetect,    // the camera looks; the next block is chosen
  kApproach,  // free move above the chosen block
  kDescend,   // down onto its top face
  kGrip,      // suction on, waiting for the grip
  kLift,      // up, clear of the table
  kCarry,     // free move above the next slot
  kPlace,     // down into the slot
  kRelease,   // suction off
  kRetreat,   // up from the tower
  kSettle,    // the tower comes to rest; the referee looks
  kHome,      // the stacker returns home
  kDone,
};
const char* to_string(BuildPhase p);

struct BuildProgress {
  int placed = 0;
  int total = 0;
  int detected = 0;  // blocks the camera saw on the table at its last look
  int looks = 0;     // pictures taken
  std::string phase;
  bool done = false;
  bool ok = false;
  std::string failure;  // machine-readable when it failed
  std::string reason;   // in words
  double start_time = 0.0, end_time = 0.0;
  std::vector<double> block_seconds;  // sim time of each placement
};

// where the build mode scatters its blocks: table regions the stacker reaches
// with the cup pointing down, clear of the tower site and of the pusher
std::vector<Eigen::AlignedBox2d> build_scatter_regions();
// the scattered blocks of a build (seeded), with the tower's manufacturing
// tolerances drawn for their sizes; throws std::invalid_argument for a count
// other than 24 or 54
std::vector<BlockPose> build_scatter(const SceneDef& scene, const TowerDef& tower, int blocks, uint64_t seed);
// the tower the build makes: levels = blocks / 3, gaps of the build
TowerDef build_tower_def(const TowerDef& base, const BuildDef& def);
// what the build's camera knows: the default top-down camera, the table, and
// the size of the target tower's blocks
VisionConfig build_vision_config(const SceneDef& scene, const TowerDef& target);

class Build {
 public:
  // `perception`: how the build sees the blocks on the table (not null)
  Build(World& world, const planners::ArmSpheres& pusher_spheres, const planners::ArmSpheres& stacker_spheres,
        const TurnDef& turn_def, const BuildDef& def, const TowerDef& target, uint64_t seed,
        std::unique_ptr<Perception> perception);
  ~Build();

  void before_step();
  void after_step();
  bool done() const { return runner_.phase() == BuildPhase::kDone; }
  BuildPhase phase() const { return runner_.phase(); }
  const BuildProgress& progress() const { return progress_; }
  // the tower as it stands: every placed block in its (level, slot), from
  // where physics has it (the level from its height, the slot from its
  // offset across the level); throws std::runtime_error if a block is out of place
  std::vector<BlockPose> built_layout() const;

 private:
  struct Seen {
    FlatBlockPose pose;
    uint32_t view_id = 0;  // id in the planner's block view
  };
  void enter(BuildPhase p);
  void fail(const std::string& failure, const std::string& reason);
  bool check(const std::optional<SkillError>& error);
  // the perception looks; the blocks it trusts on the table are kept
  void look();
  LevelSlot slot_of_index(int k) const;
  // the block view for the planner: the placed blocks where they stand, the
  // blocks the camera saw on the table as it saw them
  void update_view();
  void skip_current(const std::string& why);

  World& world_;
  BuildDef def_;
  TowerDef target_;
  TowerRules slots_;  // an empty tower of the target's layout: slot poses
  SkillPlanner planner_;
  VisionConfig vision_;
  std::unique_ptr<Perception> perception_;
  PhaseRunner<BuildPhase> runner_{BuildPhase::kDetect};
  double block_start_ = 0.0;
  BuildProgress progress_;
  std::vector<Seen> seen_;                 // the last look's blocks on the table
  std::vector<Eigen::Vector2d> unreachable_;  // where picks failed: not tried again
  std::optional<Seen> current_;
  uint32_t held_ = 0;
  std::vector<std::pair<uint32_t, LevelSlot>> placed_;
  Eigen::Isometry3d grip_X_WT_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_TB_ = Eigen::Isometry3d::Identity();  // the held block in the tool frame (as seen)
  Eigen::Isometry3d place_X_WT_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_goal_ = Eigen::Isometry3d::Identity();
  LevelSlot target_slot_;
  bool aborting_ = false;  // rising after a failed grip, nothing placed
  bool started_ = false;   // the first look is taken in the first step
};

}  // namespace jenga::game
