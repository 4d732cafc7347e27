// Look-ahead hints (issue 20): before the player chooses, each legal block is
// tried in a fork of the live physics, and what its push would do is told.
//
// A fork is an exact copy: a World built as the live one was (the same scene,
// tower and loose blocks), restored to the live state (World::capture is
// bit-exact), with a copy of the rules and of the arms' committed motions,
// and a Turn on the block with the very seed the real turn would get
// (Game::next_turn_seed). The fork runs the turn as the real turn does, the
// same skills and the same speeds, through the push and the stacker's pull,
// until the block is judged:
//   tight   the block resisted early (the pusher backs off: its way out
//           is not tried)
//   risky   another block slid or tilted past the watch's limits, in the
//           push or in the pull
//   falls   the tower fell
//   clean   the block came out and is lifted clear of its level (what is
//           left, the carry and the placing on top, is not tried)
//   failed  the robots could not do it (no path, no IK, the stacker could not take it)
// with the peak stick force and the largest displacement of another block.
// The fork never touches the live world: it has its own bodies.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/physics/world_state.h"
#include "game/game.h"

namespace jenga::game {

enum class Prediction { kClean, kTight, kRisky, kFalls, kFailed };
const char* to_string(Prediction p);
// a turn's outcome in the predictions' words (standing is clean)
Prediction prediction_of(Outcome o);

struct Hint {
  uint32_t block = 0;
  int level = -1, slot = -1;    // where the block is in the tower
  Prediction prediction = Prediction::kFailed;
  double peak_force = 0.0;      // N on the stick during the push
  double moved = 0.0;           // m: the largest displacement of another block
  double tilt = 0.0;            // rad: the largest tilt of another block
  uint32_t moved_block = 0;     // which block moved most
  double sim_seconds = 0.0;     // s the fork ran
  std::string reason;           // the turn's words
};

// the blocks a player may choose now (the one selection policy's answer)
std::vector<uint32_t> legal_blocks(const Game& game);

// what a fork is made from: copies of the live game's state between turns,
// taken on the game's thread (cheap: no world is built), so that forks can be
// built on other threads while the game goes on
struct ForkSource {
  SceneDef scene;
  TowerDef tower;
  std::vector<BlockPose> loose;
  WorldState state;     // the live world's state, read (World::peek)
  WorldState fallback;  // and its guard's fallback (World::guard_fallback)
  TowerRules rules;
  ArmSchedule schedule;
  TurnDef def;
  uint64_t seed = 0;  // the seed the next real turn gets
  planners::ArmSpheres pusher, stacker;
  uint64_t state_hash = 0, step = 0;
  uint64_t rest_key = 0;  // World::rest_key: the tower as it rests
  uint64_t world = 0;     // World::instance of the live world
};
// the game must have no turn under way (std::logic_error otherwise)
std::shared_ptr<const ForkSource> fork_source(const Game& game);

class HintFork {
 public:
  // a copy of `game`'s state to try pushes from; the game must have no turn
  // under way (std::logic_error otherwise)
  HintFork(const ArmModel& model, const Game& game);
  // the same from a source taken before (any thread)
  HintFork(const ArmModel& model, std::shared_ptr<const ForkSource> source);
  ~HintFork();
  HintFork(const HintFork&) = delete;
  HintFork& operator=(const HintFork&) = delete;

  // tries from `source` from now on, with this fork's world, when `source` is
  // of the same live world as the fork's (World::instance): a later state of
  // the same game, which the world restores exactly, and no world is built.
  // False, and nothing changes, for another live world.
  bool adopt(std::shared_ptr<const ForkSource> source);

  // the live state the hints are of (the world's state hash when forked)
  uint64_t state_hash() const;
  uint64_t step() const;

  // what the push of `block` would do; `cancelled` is asked every 50 steps
  // (nullopt: cancelled). Each try starts from the forked state.
  std::optional<Hint> try_block(uint32_t block, const std::function<bool()>& cancelled = {});
  // the whole turn on `block` played in the fork, to its end (the carry, the
  // placing and the settling too): what the real turn from this state does.
  // For calibration: `jenga hints --check` on towers a real game cannot be
  // brought back to cheaply. Returns the turn's result.
  TurnResult play_block(uint32_t block, double max_seconds);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// the look-ahead opponent's choice (issue 20), from the hints of the game's
// current state: the honest autoplay's candidates (game.autoplay_candidates),
// ranked first by what the hint predicts (clean, then risky, then tight, then
// failed, then falls; a block without a hint counts as failed), then by the
// honest ranking's first two rules (not leaving a level on one edge block;
// the depth: not the four levels under the top, nor the bottom three), then
// by how far the push and pull moved another block (in half millimetres),
// then the middle block and the push axis the pusher faces. The depth rule
// stays although the hints see the drag it avoids: without it (measured, three
// seeds) the opponent took blocks right under the top, and the blocks it then
// placed on that lighter top slid and fell, while placing or returning, in
// every game: what the hint does not try. Nullopt: no legal block is left.
std::optional<uint32_t> lookahead_choice(const Game& game, const std::map<uint32_t, Hint>& hints);

// the simulated seconds after which a fork's push is abandoned (failed)
inline constexpr double kMaxHintSeconds = 30.0;

}  // namespace jenga::game
