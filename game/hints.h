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
//   tight   the block resisted early (the pusher backed off)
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
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "game/game.h"

namespace jenga::game {

enum class Prediction { kClean, kTight, kRisky, kFalls, kFailed };
const char* to_string(Prediction p);

struct Hint {
  uint32_t block = 0;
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

class HintFork {
 public:
  // a copy of `game`'s state to try pushes from; the game must have no turn
  // under way (std::logic_error otherwise)
  HintFork(const ArmModel& model, const Game& game);
  ~HintFork();
  HintFork(const HintFork&) = delete;
  HintFork& operator=(const HintFork&) = delete;

  // the live state the hints are of (the world's state hash when forked)
  uint64_t state_hash() const { return state_hash_; }
  uint64_t step() const { return step_; }

  // what the push of `block` would do; `cancelled` is asked every 50 steps
  // (nullopt: cancelled). Each try starts from the forked state.
  std::optional<Hint> try_block(uint32_t block, const std::function<bool()>& cancelled = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint64_t state_hash_ = 0, step_ = 0;
};

// the simulated seconds after which a fork's push is abandoned (failed)
inline constexpr double kMaxHintSeconds = 30.0;

}  // namespace jenga::game
