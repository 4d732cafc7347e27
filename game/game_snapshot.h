// What every reader of a game sees (DESIGN.md "wave 2"): the game's state
// after some step as one typed, immutable value, made on the sim thread
// beside the WorldSnapshot (MuJoCo's mjData to the world's mjModel). The web
// layer, the CLI and the tests read this; JSON is made from it only at the
// edges (web/codec.h for REST and events, game/session_codec.h for files).
//
// The selection policy lives in one place: Game::selection_refusal decides
// whether a block may be selected now, Game::select applies exactly that
// decision, and the snapshot records its answer for every block, so that
// what the page shows (legal, why not) is what the sim thread would answer.
// One answer needs planning and so comes only with the select itself: whether
// the stacker could take the block once pushed out (cannot_take); from then
// on the snapshot says so too, until the tower changes.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/physics/world_types.h"
#include "game/skills/build.h"
#include "game/tower_rules.h"
#include "game/turn.h"

namespace jenga::game {

// kBuild: the seed's build mode (game/skills/build.h): the stacker first builds
// the tower from blocks scattered on the table, then the game is played on it
enum class Mode { kOnePlayer, kTwoPlayer, kAutoplay, kBuild };
const char* to_string(Mode m);
std::optional<Mode> mode_from_string(const std::string& s);

// a refused command: a machine-readable code and words for the player
struct CommandRefusal {
  std::string code;     // "illegal", "busy", "tower_fallen", "unknown_block", "cannot_take", ...
  std::string message;
};

// one block as the game sees it
struct BlockView {
  uint32_t id = 0;
  std::optional<LevelSlot> slot;          // nullopt: not in the tower (in play, discarded, loose)
  std::optional<CommandRefusal> refusal;  // why a select of it now would be refused; nullopt: it would be taken
  bool tight = false;                     // it resisted a push: known to be tight
  bool risky = false;                     // pushing it moved the tower: the pusher backed off
};

// the turn under way, or the queued one
struct TurnView {
  uint32_t block = 0;
  std::optional<Phase> phase;  // nullopt: queued, its push not started yet
  double start_time = 0.0;     // s simulated (0 while queued)
  double elapsed = 0.0;        // s simulated since it started
};

// what was accepted: a select starts a turn now or queues the block behind the one under way
struct Selection {
  uint32_t block = 0;
  bool queued = false;
};

struct GameSnapshot {
  uint64_t step = 0;
  double time = 0.0;  // s simulated
  uint64_t state_hash = 0;

  Mode mode = Mode::kOnePlayer;
  int levels = 0;
  uint64_t seed = 0;

  std::vector<BlockView> blocks;  // by block id (blocks[i].id == i)
  std::optional<TurnView> turn;   // the turn under way
  std::optional<TurnView> next;   // the queued push: selected, or under way while `turn` finishes
  bool can_queue = false;         // a select now would be queued behind the turn under way
  std::array<ArmActivity, kNumArms> arms;
  std::array<bool, kNumArms> lab_moving{};  // a lab motion of the arm is under way
  bool building = false;                    // build mode: the build is under way

  int players = 1;
  int current_player = 0;
  std::array<int, 2> score{};
  bool over = false;
  std::string over_reason;  // the game ended with the tower standing: why (empty: it fell, or not over)
  std::optional<int> loser;
  int top_level = 0;
  int highest_complete_level = -1;
  std::optional<BuildProgress> build;  // build mode only

  // every turn so far, oldest first (shared between snapshots: it changes
  // only when a turn ends)
  std::shared_ptr<const std::vector<TurnResult>> history;

  // a turn is under way
  bool busy() const { return turn.has_value(); }
  // the one selection policy's answer for `block` as of this snapshot
  // (unknown ids included): nullopt when a select would be accepted
  std::optional<CommandRefusal> can_select(uint32_t block) const;
  const BlockView* block(uint32_t id) const { return id < blocks.size() ? &blocks[id] : nullptr; }
  // the blocks the stream highlights: in play, then next
  std::vector<uint32_t> highlighted() const;
  size_t turns() const { return history ? history->size() : 0; }
  const TurnResult* last_outcome() const { return turns() ? &history->back() : nullptr; }
};

}  // namespace jenga::game
