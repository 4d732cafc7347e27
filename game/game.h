// A game of Jenga: the world, the rules, the turn in progress, the players,
// the score, and the session recording. Single-threaded: the sim thread owns
// a Game and calls step(); commands reach it at step boundaries (the web
// layer queues them). Deterministic: everything random is drawn from seeds
// in GameOptions, and every planning budget counts iterations.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "engine/physics/world.h"
#include "game/arm_motion.h"
#include "game/game_snapshot.h"
#include "game/motion.h"
#include "game/skills/build.h"
#include "game/tower_rules.h"
#include "game/turn.h"

namespace jenga::game {

struct SessionHeader;
class SessionWriter;

struct GameOptions {
  int levels = 18;
  uint64_t seed = 1;       // tower tolerances, planners, autoplay
  Mode mode = Mode::kOnePlayer;
  int hash_every = 500;    // steps between recorded state hashes
  std::string record_path; // where the session goes; empty: not recorded
  TurnDef turn;
  BuildDef build;              // build mode only
  bool autoplay_after_build = false;  // build mode: the robots play the built tower
  // autoplay mode: the look-ahead opponent (issue 20) chooses from the hints,
  // outside the game (web/runtime, jenga play), and its choices are recorded
  // as selects ("lookahead"); the game's own honest choice is not made
  bool lookahead = false;
};

class Game {
 public:
  // builds the world (SceneError / std::invalid_argument naming the field on bad input)
  Game(const ArmModel& model, const SceneDef& scene, const GameOptions& options);
  ~Game();

  // the selection policy, the one place it is decided: why a select of
  // `block` now would be refused (nullopt: it would be accepted). select()
  // applies exactly this, and snapshot() records it for every block
  std::optional<CommandRefusal> selection_refusal(uint32_t block) const;
  // starts a turn on `block`, or refuses; the game is unchanged when refused.
  // `source` is recorded ("player", "autoplay"). During a turn (one player
  // and autoplay) the block is queued: its push starts as soon as the block
  // in play is in the cup, off the tower, while the stacker carries it on
  // (can_queue). A queued block the stacker could not take once pushed out
  // is refused when its turn would start (take_late_refusal).
  std::optional<CommandRefusal> select(uint32_t block, const std::string& source = "player");
  // a select now would be queued behind the turn under way
  bool can_queue() const;
  // the refusal of a queued block when its turn was to start, once
  std::optional<CommandRefusal> take_late_refusal();

  // one physics step: the turn's servo commands, the step, the turn's phase,
  // autoplay's next choice, the session's hashes
  void step();
  // steps until the current turn (if any) is over, at most `max_steps`
  void run_turn(uint64_t max_steps);

  bool busy() const { return turn_ != nullptr; }
  // the block of the turn under way (the snapshot's turn), if any
  std::optional<uint32_t> block_in_play() const;
  // the blocks the picture highlights: in play, then queued next (cheap:
  // the export asks every frame)
  std::vector<uint32_t> highlighted() const;
  // lab mode (issue 9): moves `arm` through its servos along `waypoints`
  // (joint configurations; the first is the arm's measured one within
  // kMoveStartTolerance), timed by the planners' time parameterization.
  // Refused while a turn or the build runs, or for bad waypoints (the words
  // name the waypoint and joint); a motion of the same arm under way is
  // replaced. Recorded as {"op":"move_arm","arm","waypoints","source"}.
  // why a lab motion would be refused now, before its waypoints are looked at
  // (a turn or the build has the arms); nullopt: the arms are free
  std::optional<CommandRefusal> lab_refusal() const;
  std::optional<CommandRefusal> move_arm(ArmId arm, const std::vector<JointVector>& waypoints,
                                         const std::string& source = "lab");
  // a lab motion of this arm (of either arm) is under way
  bool moving(ArmId arm) const { return motions_[arm_index(arm)].has_value(); }
  bool moving() const { return moving(ArmId::kPusher) || moving(ArmId::kStacker); }
  // build mode: the build is under way (no turn may start yet)
  bool building() const { return build_ != nullptr && !build_->done(); }
  // build mode: how the build went (nullopt in the other modes)
  std::optional<BuildProgress> build_progress() const;
  bool over() const { return over_; }
  // why the game ended with the tower standing (the robots could not go on); empty otherwise
  const std::string& over_reason() const { return over_reason_; }
  int score(int player) const { return score_[player]; }
  int current_player() const { return player_; }
  int players() const { return options_.mode == Mode::kTwoPlayer ? 2 : 1; }
  std::optional<int> loser() const { return loser_; }
  const std::vector<TurnResult>& history() const { return *history_; }
  const std::set<uint32_t>& tight_blocks() const { return tight_; }
  const std::set<uint32_t>& risky_blocks() const { return risky_; }
  const GameOptions& options() const { return options_; }
  const World& world() const { return world_; }
  World& world() { return world_; }
  const TowerRules& rules() const { return rules_; }
  // what the arms are doing, for the UI
  ArmActivity activity(ArmId arm) const;
  std::optional<Phase> phase() const;
  // autoplay's choice for the next turn (deterministic from the seed)
  std::optional<uint32_t> autoplay_choice();
  // the blocks the honest autoplay would choose from, best first, by its
  // ranking alone (no random draw: the game is unchanged); each with its key
  struct Candidate {
    uint32_t block = 0;
    std::array<int, 4> key{};  // lone edge, depth, not the middle, the other push axis
  };
  std::vector<Candidate> autoplay_candidates() const;

  // the game's state now, typed and immutable (game/game_snapshot.h); the
  // world's snapshot `snap` is the one taken at this step (one per publish)
  GameSnapshot snapshot(const WorldSnapshot& snap) const;
  GameSnapshot snapshot() const { return snapshot(world_.snapshot()); }
  // every turn so far, shared with the snapshots
  const std::shared_ptr<const std::vector<TurnResult>>& shared_history() const { return history_; }

  // what a turn started now would start from (game/hints.h forks it): the
  // seed of its plans, the arms' committed motions, the arms' spheres
  uint64_t next_turn_seed() const { return options_.seed * 7919u + static_cast<uint64_t>(turns_started_); }
  const ArmSchedule& schedule() const { return schedule_; }
  const planners::ArmSpheres& spheres(ArmId arm) const {
    return arm == ArmId::kPusher ? pusher_spheres_ : stacker_spheres_;
  }

  // the session: the header this game records, closing the file cleanly
  SessionHeader session_header() const;
  void close_session();
  // the session file is being written (false: not asked for, or stopped by an error)
  bool recording() const { return session_ != nullptr; }
  // why the recording stopped or never started (a full disk, an unwritable
  // folder); empty while all is well. The game goes on unrecorded.
  const std::string& recording_error() const { return recording_error_; }

 private:
  // starts the turn of a selected block (after the turn before, or during it
  // as a queued push); a refusal leaves the game as it was. `command` is
  // recorded once the turn starts (a queued one was recorded when queued)
  // `source` is recorded with the command ("player", "autoplay")
  std::optional<CommandRefusal> start_turn(uint32_t block, bool queued, const std::string* record_source = nullptr);
  // the queued block's turn, if its time has come
  void start_queued();
  void end_turn(std::unique_ptr<Turn>& turn);
  void end_build();
  bool autoplays() const;
  // the ranking of autoplay_choice, after shuffling with `rng` (nullptr: by id)
  std::vector<Candidate> ranked_candidates(std::mt19937_64* rng) const;
  void record_select(uint32_t block, const std::string& source);
  // the motion frame of this step, when one is due
  void record_motion();
  // runs a write to the session; an I/O error stops the recording (kept in
  // recording_error_) and the game goes on
  template <class Write>
  void record(Write&& write);

  const ArmModel& model_;
  GameOptions options_;
  World world_;
  TowerRules rules_;
  planners::ArmSpheres pusher_spheres_;
  planners::ArmSpheres stacker_spheres_;
  ArmSchedule schedule_;        // the arms' motions, shared by the turn and a queued push
  std::unique_ptr<Turn> turn_;  // the turn under way
  std::unique_ptr<Turn> next_;  // the queued push under way, while turn_ finishes
  std::optional<uint32_t> queued_;  // selected, waiting for its push to start
  std::optional<CommandRefusal> late_refusal_;
  std::array<std::optional<ArmMotion>, kNumArms> motions_;  // lab motions (move_arm)
  std::unique_ptr<Build> build_;
  // copied on write when a turn ends, so a snapshot shares it for free
  std::shared_ptr<const std::vector<TurnResult>> history_ = std::make_shared<const std::vector<TurnResult>>();
  std::set<uint32_t> tight_;
  std::set<uint32_t> risky_;  // pushing them moved the tower: the pusher backed off
  std::set<uint32_t> untakeable_;  // refused since the last standing turn: the stacker could not take them
  std::optional<int> last_pushed_level_;  // the level of the last block the pusher went for
  std::mt19937_64 autoplay_rng_;
  int turns_started_ = 0;
  int player_ = 0;
  int score_[2] = {0, 0};
  bool over_ = false;
  // the robots failed this many turns in a row; at kMaxFailedInRow the game ends (over_reason_)
  static constexpr int kMaxFailedInRow = 3;
  int failed_in_row_ = 0;
  std::string over_reason_;  // why a game ended with the tower standing (empty: it fell)
  // no turn under way or queued, and every legal block is refused (tight or
  // risky since it was tried, or the stacker cannot take it since the tower
  // last changed): no click and no autoplay choice can start a turn, so the
  // game ends, saying why, rather than refusing every block for ever
  void end_if_nothing_left();
  // why a legal block is set aside until the tower changes (the one test of
  // selection_refusal, the autoplay ranking and end_if_nothing_left)
  enum class SetAside { kNone, kTight, kRisky, kUntakeable };
  SetAside set_aside(uint32_t block) const;
  std::optional<int> loser_;
  std::unique_ptr<SessionWriter> session_;
  std::string recording_error_;
  MotionEncoder motion_;
  int64_t motion_frames_ = 0;     // motion frames taken so far
  uint64_t next_motion_step_ = 1; // the step of the next one
  uint64_t ode_seed_ = 0;  // ODE's random seed when the world was built
};

}  // namespace jenga::game
