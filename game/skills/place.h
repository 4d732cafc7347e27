// The stacker's carry and place (issue 6, step 4 of a turn; the build's too):
// a free move with the block in the cup to a hover pose over the next slot,
// crosswise, either way round, then down into the slot, suction off, and up
// from the tower. The goals are pure geometry (carry_goals, ...); PlaceSkill
// plans them and keeps the books of the slot.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "engine/physics/world.h"
#include "game/skills/skill_planner.h"
#include "game/tower_rules.h"
#include "game/turn_def.h"

namespace jenga::game {

// where a block held at X_TB (in the tool frame) is let go over the slot at
// X_WS: `drop` above it
Eigen::Isometry3d release_pose(const Eigen::Isometry3d& X_WS, double drop);
// where a block of `size` goes into `place` on the tower as it actually
// stands (issue 17): on the top faces of the level below as physics has them
// (a leaning or settled tower is not where the nominal layout says), square
// to that level, and beside the blocks already in its level with
// `extra_gap` more than the nominal gap between them, so that it comes down
// beside its neighbours rather than onto their edges. The nominal slot
// (TowerRules::slot_pose) where the level below is missing
Eigen::Isometry3d placement_pose(const World& world, const TowerRules& rules, LevelSlot place,
                                 const Eigen::Vector3d& size, double extra_gap);
// where the carry lets go of a block of `size` for `place` (PlaceSkill::carry):
// `drop` above its placement_pose
Eigen::Isometry3d carry_release_pose(const World& world, const TowerRules& rules, LevelSlot place,
                                     const Eigen::Vector3d& size, double drop);
// how far a block at X_WB lies from where it was put down (X_WS): its centre's
// horizontal and vertical offsets (m) and the turn of its long axis (rad, mod pi)
struct PlacementError {
  double lateral = 0.0;
  double vertical = 0.0;
  double yaw = 0.0;
};
PlacementError placement_error(const Eigen::Isometry3d& X_WS, const Eigen::Isometry3d& X_WB);

// the hover poses, `hover` above the release pose X_WR, from which the block
// held at X_TB goes straight down into the slot: the block is symmetric end
// for end, so either way round (turned about its own centre), the one the
// tool at X_WT turns least to first
std::vector<Eigen::Isometry3d> carry_goals(const Eigen::Isometry3d& X_WR, const Eigen::Isometry3d& X_TB,
                                           const Eigen::Isometry3d& X_WT, double hover);
// the straight lines after the carry: down into the slot and back up
std::vector<Eigen::Vector3d> carry_follow_up(double hover);

class PlaceSkill {
 public:
  PlaceSkill(World& world, SkillPlanner& planner, TowerRules& rules, const TurnDef& def, uint32_t block);

  // the free move over the slot with the block in the cup. The first carry
  // reserves the next slot for the block (a queued push goes to the one after)
  std::optional<SkillError> carry();
  // the slot the block goes to, once the carry began
  const std::optional<LevelSlot>& target() const { return target_; }
  // down toward the slot: quickly to a few mm above it, then slowly
  // (lower_slowly) the rest, so that the block neither slides nor bounces
  std::optional<SkillError> lower();
  // the slow last part of the descent; false when it is done already
  bool lowers_slowly() const { return !slow_started_; }
  std::optional<SkillError> lower_slowly();
  void release();  // suction off
  void land();     // the block is in its slot, in the books
  // straight up from the top: nothing of the level placed into or the one under it can be in the way
  std::optional<SkillError> rise();
  // where the block was put down (its pose in the slot), once carried
  const Eigen::Isometry3d& put_down() const { return slot_X_WS_; }

 private:
  World& world_;
  SkillPlanner& planner_;
  TowerRules& rules_;
  const TurnDef& def_;
  uint32_t block_;
  std::optional<LevelSlot> target_;
  Eigen::Isometry3d place_X_WT_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d slot_X_WS_ = Eigen::Isometry3d::Identity();
  bool slow_started_ = false;
};

}  // namespace jenga::game
