// One turn of Jenga, executed physically (issue 6): the pusher plans to a
// pre-push pose on the block's axis and pushes it out along that axis while
// watching the stick force; a block that resists early is "tight" and the
// pusher backs off. The stacker then plans to the protruding end, grips the
// top face with the suction cup, pulls the block clear, carries it over the
// tower and places it in the next slot of the top level, crosswise. Then the
// tower settles and the referee looks. Every motion goes through the joint
// servos; every failure ends the turn with a typed reason.
//
// The turn is a phase machine advanced once per physics step by the sim
// thread: `before_step` commands the arms, the caller steps the world,
// `after_step` reads the measurements. Planning happens inside a step and is
// deterministic (iteration budgets, seeds derived from the game seed).
#pragma once

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "engine/physics/world.h"
#include "game/skills/skill_planner.h"
#include "game/tower_rules.h"
#include "game/turn_def.h"
#include "planners/arm_checker.h"
#include "planners/arm_spheres.h"
#include "planners/motion_validator.h"
#include "planners/planner.h"
#include "planners/trajectory.h"

namespace jenga::game {

enum class Phase {
  kIdle,
  kPusherApproach,   // free move to the pre-push pose
  kPushing,          // the push along the block's axis: the probe, slowly through the tight window
  kPushingOut,       // the rest of the push, faster, once the block gave
  kPusherRetract,    // back out along the axis
  kPusherClear,      // home, when the stacker could not take the block with the pusher where it was
  kStackerApproach,  // free move above the protruding end
  kStackerDescend,   // down onto the top face
  kGripping,         // suction on, waiting for the grip
  kPulling,          // the block out along its axis
  kLifting,          // up, clear of the level
  kCarrying,         // free move above the target slot
  kPlacing,          // down into the slot
  kReleasing,        // suction off
  kStackerRetreat,   // up and free move home
  kRecovering,       // after a failure at the tower: suction off, straight up, home
  kSettling,         // the tower comes to rest
  kDone,
};
const char* to_string(Phase p);
// the arm that works in the phase (the stacker settles: it goes home)
ArmId phase_arm(Phase p);

enum class Outcome {
  kStanding,  // the block is on top and the tower stands: a successful turn
  kTight,     // the block resisted early: nothing moved, choose again (no penalty)
  kFallen,    // the tower fell: game over
  kFailed,    // the robots could not do it (no IK, no path, grip lost): reason says why
};
const char* to_string(Outcome o);

struct TurnResult {
  uint32_t block = 0;
  LevelSlot from;
  std::optional<LevelSlot> to;
  Outcome outcome = Outcome::kFailed;
  std::string reason;           // in words
  std::string failure;          // machine-readable: "no_ik", "no_path", "grip_failed", ...
  double start_time = 0.0;      // s simulated
  double end_time = 0.0;
  double peak_push_force = 0.0; // N
  double push_distance = 0.0;   // m the stick moved the block
  // when each phase began (s simulated), in order: where the time of a turn
  // goes, and in which phase it ended
  std::vector<std::pair<Phase, double>> phases;
};

// what the UI shows of each arm
struct ArmActivity {
  std::string phase = "idle";
  double force = 0.0;  // N on the tool, for the pusher's gauge
};

class Turn {
 public:
  // `schedule` is shared with the turn before when this one is a queued push
  // (`queued`): it then starts with the pusher only, and gets the stacker
  // once the turn before lets it go (acquire_stacker)
  Turn(World& world, TowerRules& rules, const planners::ArmSpheres& pusher_spheres,
       const planners::ArmSpheres& stacker_spheres, const TurnDef& def, uint32_t block, uint64_t seed,
       ArmSchedule* schedule = nullptr, bool queued = false);

  // the arms this turn commands
  bool owns(ArmId arm) const { return planner_.owns(arm); }
  // a queued push may set off now: the block is off the tower, in the cup,
  // and the pusher is this turn's and at rest
  bool takes_queued_push() const;
  // the queued push takes the pusher
  void release_pusher() { planner_.set_owns(ArmId::kPusher, false); }
  // a queued push is under way: once this turn's block is placed the stacker
  // waits over the tower instead of going home (it goes to the next block from there)
  void want_stacker() { stacker_wanted_ = true; }
  // the turn before is over: the stacker is this turn's too
  void acquire_stacker() { planner_.set_owns(ArmId::kStacker, true); }
  // the push waits while `held`: a queued push touches the tower only once
  // the turn before is over (its block placed, the tower settled and judged),
  // so every push meets a tower at rest, as in a game without a queue
  void set_push_held(bool held) { push_held_ = held; }
  // the game is over (the tower fell in the other turn): the turn ends as it stands
  void abort(const std::string& reason);

  // commands the arms for the coming step
  void before_step();
  // reads the step's results and advances the phase
  void after_step();

  bool done() const { return phase_ == Phase::kDone; }
  // set when the turn was refused before anything moved (the stacker could
  // not take the block once pushed out): the caller drops the turn
  const std::optional<std::string>& refusal() const { return refusal_; }
  Phase phase() const { return phase_; }
  const TurnResult& result() const { return result_; }
  ArmActivity activity(ArmId arm) const;

 private:
  void enter(Phase p);
  void fail(const std::string& failure, const std::string& reason);
  void finish(Outcome outcome, const std::string& reason);
  bool motion_done(ArmId arm) const { return planner_.motion_done(arm); }

  // the shared planning helpers (game/skills/skill_planner.h); each returns
  // false after calling fail(). A free move keeps the goal it reached in
  // last_goal_; its follow-up lines touch the block in play on purpose.
  bool plan_free(ArmId arm, const std::vector<Eigen::Isometry3d>& goals, const std::string& what,
                 const std::vector<Eigen::Vector3d>& follow_up = {},
                 const std::vector<Capsule>& attached = {}, const std::set<uint32_t>& skip = {});
  bool plan_home(ArmId arm, const std::vector<Capsule>& attached = {});
  bool plan_line(ArmId arm, const Eigen::Isometry3d& X_WT, double speed, const std::string& what,
                 const std::set<uint32_t>& skip, const std::vector<Capsule>& attached = {});
  // false on an error: a wait (the other arm is in the way) plans the phase
  // again once the other arm rests; anything else fails the turn
  bool check(const std::optional<SkillError>& error);
  double tool_force(ArmId arm) const;
  // plans the stacker to the protruding end (nullopt: it set off)
  std::optional<SkillError> start_stacker_approach();

  World& world_;
  TowerRules& rules_;
  TurnDef def_;
  SkillPlanner planner_;
  Phase phase_ = Phase::kIdle;
  double phase_start_ = 0.0;
  uint64_t steps_ = 0;
  TurnResult result_;

  // the push
  Eigen::Vector3d push_dir_W_ = Eigen::Vector3d::Zero();  // unit, along the block's long axis
  Eigen::Vector3d contact_W_ = Eigen::Vector3d::Zero();   // the end face centre at the start
  Eigen::Isometry3d pre_push_X_WT_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d block_start_W_ = Eigen::Vector3d::Zero();
  std::set<uint32_t> push_skip_;  // the block and the levels next to it: the tools work between them
  double filtered_force_ = 0.0;   // N, the stick force low-passed (kForceTau)
  std::optional<std::string> refusal_;
  bool pusher_cleared_ = false;   // the pusher went home to make room for the stacker
  bool grip_retried_ = false;     // the cup came down a little more once
  bool recover_home_ = false;     // the recovery's rise is done: going home
  std::string recover_failure_, recover_reason_;  // why the turn failed, reported once recovered
  double tight_threshold_ = 0.0;  // N for this block (TurnDef::tight_force and its growth with depth)
  // the pick and place
  LevelSlot target_;
  Eigen::Isometry3d grip_X_WT_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_TB_ = Eigen::Isometry3d::Identity();  // held block in the tool frame
  Eigen::Isometry3d place_X_WT_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_goal_ = Eigen::Isometry3d::Identity();
  std::optional<Outcome> pending_outcome_;
  bool stacker_prestarted_ = false;  // the stacker set off during the pusher's retract
  bool pulled_ = false;  // the block has begun to leave the tower
  bool waiting_ = false;  // the phase's plan waits for the other arm to come to rest
  bool stacker_wanted_ = false;  // the next turn waits for the stacker: no way home
  bool push_held_ = false;       // the turn before is not over: the push waits
};

}  // namespace jenga::game
