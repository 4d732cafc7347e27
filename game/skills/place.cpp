#include "game/skills/place.h"

#include <numbers>

#include "game/planning_scene.h"

namespace jenga::game {

namespace {

const Eigen::Vector3d kUp_W(0, 0, 1);

}  // namespace

Eigen::Isometry3d release_pose(const Eigen::Isometry3d& X_WS, double drop) { return translated(X_WS, kUp_W * drop); }

std::vector<Eigen::Isometry3d> carry_goals(const Eigen::Isometry3d& X_WR, const Eigen::Isometry3d& X_TB,
                                           const Eigen::Isometry3d& X_WT, double hover) {
  const Eigen::Isometry3d place = X_WR * X_TB.inverse();
  const Eigen::Isometry3d flipped =
      X_WR * Eigen::Isometry3d(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ())) * X_TB.inverse();
  std::vector<Eigen::Isometry3d> goals = {translated(place, kUp_W * hover), translated(flipped, kUp_W * hover)};
  if (pose_turn(X_WT, flipped) < pose_turn(X_WT, place)) std::swap(goals[0], goals[1]);
  return goals;
}

std::vector<Eigen::Vector3d> carry_follow_up(double hover) { return {-kUp_W * hover, kUp_W * hover}; }

PlaceSkill::PlaceSkill(World& world, SkillPlanner& planner, TowerRules& rules, const TurnDef& def, uint32_t block)
    : world_(world), planner_(planner), rules_(rules), def_(def), block_(block) {}

std::optional<SkillError> PlaceSkill::carry() {
  // the slot is the block's from now on: a queued push goes to the next
  if (!target_) {
    target_ = rules_.next_placement();
    rules_.reserve(block_, *target_);
  }
  const Eigen::Isometry3d X_WR = release_pose(rules_.slot_pose(*target_), def_.place_drop);
  const WorldSnapshot snap = world_.snapshot();
  const ArmSnapshot& st = snap.arms[arm_index(ArmId::kStacker)];
  const BlockState b = world_.block(BlockId{block_});
  const Eigen::Isometry3d X_TB = st.X_WT.inverse() * b.X_WB;  // the held block in the tool frame
  FreeMoveRequest move;
  move.goals = carry_goals(X_WR, X_TB, st.X_WT, def_.hover);
  move.what = "carry the block over the tower";
  move.follow_up = carry_follow_up(def_.hover);
  move.attached = {carried_block_capsule(st.X_WF, b.X_WB, b.size)};
  move.skip = {block_};
  move.line_skip = {block_};
  Eigen::Isometry3d reached;
  auto error = planner_.plan_free(ArmId::kStacker, move, &reached);
  if (!error) place_X_WT_ = translated(reached, -kUp_W * def_.hover);
  return error;
}

std::optional<SkillError> PlaceSkill::lower() {
  return planner_.plan_line(ArmId::kStacker, place_X_WT_, def_.cartesian_speed, "lower the block into its slot",
                            {block_});
}

void PlaceSkill::release() { world_.set_suction(ArmId::kStacker, false); }

void PlaceSkill::land() { rules_.place(block_, *target_); }

std::optional<SkillError> PlaceSkill::rise() {
  const Eigen::Isometry3d up =
      translated(world_.snapshot().arms[arm_index(ArmId::kStacker)].X_WT, kUp_W * def_.hover);
  return planner_.plan_line(ArmId::kStacker, up, def_.cartesian_speed, "rise from the tower",
                            blocks_in_levels(rules_, target_->level - 1, target_->level, block_));
}

}  // namespace jenga::game
