// The tower as levels and slots, and the rules of Jenga, on top of the live
// physics: each block keeps the (level, slot) it was built or placed in, and
// where it *is* comes from the simulated poses, so a block that has slid is
// judged where physics says it is.
//
// Rules (standard Jenga): a block may be taken only from below the highest
// completed level; it is placed on top, crosswise to the level below,
// completing the top level before a new one starts. The tower has fallen when
// any block other than the one in play drops more than 1 cm below its level or
// leaves the footprint (the criterion of Jenga robot benchmarks).
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/physics/scene_def.h"

namespace jenga::game {

struct LevelSlot {
  int level = 0;
  int slot = 0;
  bool operator==(const LevelSlot&) const = default;
};

// why a block may not be taken
enum class Refusal {
  kNone,
  kUnknownBlock,     // no such block id
  kNotInTower,       // already taken, or fallen out
  kAboveLimit,       // in or above the highest completed level
  kInPlay,           // the block of the current turn
  kTowerFallen,      // the game is over
};
const char* to_string(Refusal r);
std::string describe(Refusal r, uint32_t block, const std::string& detail = "");

// fall criterion: a block counts as fallen when its centre is this far below
// its level's nominal centre height (Jenga robot benchmarks use 1 cm)
constexpr double kFallDrop = 0.01;
// ... or when its centre leaves the tower's footprint by more than this: the
// footprint is the square of side `length` around the tower axis; past half a
// block width beyond it a block no longer rests on the middle of the level below
constexpr double kFootprintMargin = 0.0125;

struct FallReport {
  bool fallen = false;
  uint32_t block = 0;  // the first block found out of place
  std::string reason;  // in words, for the player
};

class TowerRules {
 public:
  // the tower as built: every block of the layout in its (level, slot)
  TowerRules(const TowerDef& tower, const SceneDef& scene, const std::vector<BlockPose>& built);

  int block_count() const { return static_cast<int>(slot_of_.size()); }
  bool has_block(uint32_t id) const { return slot_of_.count(id) > 0; }
  // the block's assigned place; nullopt while it is in play or unknown
  std::optional<LevelSlot> slot_of(uint32_t id) const;
  // the block in a place, if any
  std::optional<uint32_t> block_at(LevelSlot place) const;

  int top_level() const;  // highest level holding any block
  bool level_complete(int level) const;
  // the highest level with all three slots filled (-1 if none)
  int highest_complete_level() const;

  // may `id` be taken now? kNone when legal
  Refusal legality(uint32_t id) const;
  // every block that may be taken now
  std::vector<uint32_t> legal_blocks() const;

  // where the next block goes: the next free slot of an incomplete top level
  // (middle first, then the sides), else slot 1 of a new level crosswise. A
  // reserved slot (a block on its way there) counts as filled
  LevelSlot next_placement() const;
  // a block in play is on its way to `place` (it is carried): the next
  // placement is the one after; place() fills the slot and ends the reservation
  void reserve(uint32_t id, LevelSlot place);
  // the nominal pose of a place (long axis along x on even levels, y on odd)
  Eigen::Isometry3d slot_pose(LevelSlot place) const;
  double level_center_z(int level) const;

  // bookkeeping of a turn: the block leaves its place, then lands in the next.
  // Two blocks may be in play at once: one carried to the top while the next
  // is pushed out (a queued push)
  void take(uint32_t id);
  void place(uint32_t id, LevelSlot place);
  // the block in play is out of the game (dropped beside the tower after it
  // was pulled out): no longer in the tower, no longer judged by the referee
  void discard(uint32_t id);
  bool in_play(uint32_t id) const { return in_play_.count(id) > 0; }
  const std::set<uint32_t>& in_play() const { return in_play_; }

  // the books as they would be once `id` is taken (a copy: these are
  // unchanged); throws like take()
  TowerRules without(uint32_t id) const;

  // the fall criterion against the live poses (block id -> X_WB); the block in
  // play is exempt
  FallReport check_fall(const std::map<uint32_t, Eigen::Isometry3d>& X_WB) const;

 private:
  TowerDef tower_;
  SceneDef scene_;
  std::map<uint32_t, std::optional<LevelSlot>> slot_of_;  // nullopt: in play
  std::map<std::pair<int, int>, uint32_t> at_;            // (level, slot) -> id
  std::set<uint32_t> in_play_;
  std::set<uint32_t> discarded_;
  std::map<std::pair<int, int>, uint32_t> reserved_;  // (level, slot) -> the block on its way there
};

// the blocks the rules have in levels lo..hi, and `block` (the one in play,
// wherever it is): the blocks a tool works between on purpose
std::set<uint32_t> blocks_in_levels(const TowerRules& rules, int lo, int hi, uint32_t block);

}  // namespace jenga::game
