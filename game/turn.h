// One turn of Jenga, executed physically (issue 6): the pusher plans to a
// pre-push pose on the block's axis and pushes it out along that axis while
// watching the stick force; a block that resists early is "tight" and the
// pusher backs off. The stacker then plans to the protruding end, grips the
// top face with the suction cup, pulls the block clear, carries it over the
// tower and places it in the next slot of the top level, crosswise. Then the
// tower settles and the referee looks. Every motion goes through the joint
// servos; every failure ends the turn with a typed reason.
//
// The turn runs on a phase machine (game/skills/phase_runner.h) advanced
// once per physics step by the sim thread: `before_step` commands the arms,
// the caller steps the world, `after_step` reads the measurements. Planning
// happens inside a step and is deterministic (iteration budgets, seeds
// derived from the game seed).
#pragma once

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "engine/physics/world.h"
#include "game/skills/phase_runner.h"
#include "game/skills/place.h"
#include "game/skills/push.h"
#include "game/skills/skill_planner.h"
#include "game/skills/take_skill.h"
#include "game/skills/tower_watch.h"
#include "game/tower_rules.h"
#include "game/turn_def.h"
#include "planners/arm_spheres.h"

namespace jenga::game {

enum class Phase {
  kIdle,
  kPusherApproach,   // free move to the pre-push pose
  kPushing,          // the push along the block's axis: the probe, slowly through the tight window
  kPushingOut,       // the rest of the push, faster, once the block gave
  kPusherRetract,    // back out along the axis
  kPusherClear,      // home, when the stacker could not take the block with the pusher where it was
  kPusherRecovering, // after a failure with the stick in the tower: back out along the push, home
  kStackerApproach,  // free move above the protruding end
  kStackerDescend,   // down onto the top face
  kGripping,         // suction on, waiting for the grip
  kPulling,          // the block out along its axis
  kLifting,          // up, clear of the level
  kCarrying,         // free move above the target slot
  kPlacing,          // down into the slot
  kReleasing,        // suction off
  kStackerRetreat,   // up and free move home
  kPuttingBack,      // the pull moved the tower: the block back where the pull began, then let go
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
  // the tower moved while the robots acted on it (another block slid or
  // tilted): they backed off before it fell; choose again (no penalty)
  kRisky,
  kFallen,    // the tower fell: game over
  kFailed,    // the robots could not do it (no IK, no path, grip lost): reason says why
};
const char* to_string(Outcome o);

// an arm touched a block where the phase did not mean it to (the first touch
// of each arm part and block in each phase): what a real arm feels as an
// unexpected joint torque
struct ArmTouch {
  Phase phase = Phase::kIdle;
  ArmId arm = ArmId::kPusher;
  int link = 0;        // 1..6, 7 the tool
  uint32_t block = 0;
  double time = 0.0;   // s simulated
};

// the most the tower moved during a phase (every block but the one in play,
// against where it lay when the turn began)
struct PhaseWatch {
  Phase phase = Phase::kIdle;
  Disturbance worst;
};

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
  std::vector<ArmTouch> touches;  // unplanned contacts of the arms with the tower
  std::vector<PhaseWatch> watch;  // per phase entered, in order
  // standing: how far the placed block lies, once the tower settled, from
  // where it was put down (verified from the poses)
  std::optional<PlacementError> placed;
};

// what the UI shows of each arm
struct ArmActivity {
  std::string phase = "idle";
  double force = 0.0;  // N on the tool, for the pusher's gauge
};

// what a turn works with, shared with the game and the turns around it
struct TurnContext {
  World& world;
  TowerRules& rules;  // the block leaves its place at the start and lands on top at the end
  const planners::ArmSpheres& pusher_spheres;
  const planners::ArmSpheres& stacker_spheres;
  const TurnDef& def;  // copied by the turn
  // shared with the turn before when this one is a queued push (nullptr: the turn's own)
  ArmSchedule* schedule = nullptr;
};

// which turn
struct TurnStart {
  uint32_t block = 0;  // the block to push out, in the tower
  uint64_t seed = 0;   // every plan's seed is drawn from it
  // a queued push: the turn starts with the pusher only, and gets the
  // stacker once the turn before lets it go (acquire_stacker)
  bool queued = false;
};

// A turn is the composition of the pusher's push (game/skills/push.h), the
// stacker's take (take_skill.h) and its carry and place (place.h), run on
// one phase machine (phase_runner.h); what is left here is the order of the
// skills, the recovery after a failure at the tower, the settling, and the
// referee who watches throughout.
class Turn {
 public:
  // throws std::invalid_argument if the block is not in the tower. The take
  // is checked before anything moves (refusal())
  Turn(const TurnContext& context, const TurnStart& start);
  Turn(const Turn&) = delete;
  Turn& operator=(const Turn&) = delete;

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

  bool done() const { return runner_.phase() == Phase::kDone; }
  // set when the turn was refused before anything moved (the stacker could
  // not take the block once pushed out): the caller drops the turn
  const std::optional<std::string>& refusal() const { return refusal_; }
  Phase phase() const { return runner_.phase(); }
  const TurnResult& result() const { return result_; }
  // the outcome already known while the turn still runs: a block found
  // tight or risky in the push, the pusher backing out (the turn ends so once
  // it is out, unless the tower falls meanwhile); nullopt otherwise
  struct Verdict {
    Outcome outcome;
    std::string reason;
  };
  std::optional<Verdict> decided() const;
  ArmActivity activity(ArmId arm) const;

 private:
  // what the turn finds before it starts: where the block is, the push along
  // its axis, the blocks the tools work between
  struct Opening {
    LevelSlot from;
    BlockState block;
    PushLine line;
    std::set<uint32_t> skip;  // the block and the levels next to it
    double tight_threshold = 0.0;  // N (TurnDef::tight_force and its growth with depth)
  };
  static Opening open(const World& world, const TowerRules& rules, const TurnDef& def, uint32_t block);

  // the recovery after a failure at the tower: suction off, straight up, then home
  enum class Recovery { kRising, kGoingHome };

  void enter(Phase p);
  void recover();
  void recover_pusher();  // the stick out of the tower along the push, then home
  // a recovering arm's motion is over and it is home (planning the way home
  // once risen); false while it is still on its way
  bool recovered_home(ArmId arm);
  std::set<uint32_t> all_blocks() const;  // every block of the world (the recovery leaves them out)
  void fail(const std::string& failure, const std::string& reason);
  void finish(Outcome outcome, const std::string& reason);
  // a push backed off from (tight, risky, or its block left astray): the turn ends with `v`
  void end_backed_off(const Verdict& v);
  bool motion_done(ArmId arm) const { return planner_.motion_done(arm); }
  // false on an error: a wait (the other arm is in the way) plans the phase
  // again once the other arm rests; anything else fails the turn
  bool check(const std::optional<SkillError>& error);
  double tool_force(ArmId arm) const;
  // logs the step's touches of the arms the phase did not mean (result_.touches)
  void log_touches();
  // "block 31 of level 18 moved 5 mm and tilted 1 deg while block 52 was <verb>"
  std::string disturbed(const Disturbance& d, const std::string& verb) const;
  // the tower's disturbance of the step into the phase's record (result_.watch)
  void log_watch();

  World& world_;
  TowerRules& rules_;
  TurnDef def_;
  SkillPlanner planner_;
  TurnResult result_;
  PhaseRunner<Phase> runner_;  // logs into result_.phases
  uint64_t steps_ = 0;
  Opening opening_;
  PushSkill push_;
  TakeSkill take_;
  PlaceSkill place_;
  TowerWatch since_start_;  // the tower against the turn's start (result_.watch)
  std::optional<std::string> refusal_;
  Recovery recovery_ = Recovery::kRising;
  std::string recover_failure_, recover_reason_;  // why the turn failed, reported once recovered
  Outcome recover_outcome_ = Outcome::kFailed;    // (risky: the block was put back)
  // a tight or risky push backing out as after a failure (its straight back-off could not be planned)
  std::optional<Verdict> backoff_verdict_;
  bool astray_ = false;  // the push left the block where the stacker cannot take it (risky)
  std::optional<Verdict> backed_off_;  // tight or risky: the tower settles before the turn ends with it
  std::string pull_disturbed_;                    // what moved while the block was pulled
  bool stacker_wanted_ = false;  // the next turn waits for the stacker: no way home
  bool push_held_ = false;       // the turn before is not over: the push waits
  bool freeing_ = false;         // the turn began with the stick in the tower: it backs out first
};

}  // namespace jenga::game
