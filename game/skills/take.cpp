#include "game/skills/take.h"

#include <algorithm>
#include <array>
#include <numbers>

#include "game/skills/skill_planner.h"
#include "robots/ik.h"

namespace jenga::game {

namespace {

constexpr double kCupRadius = 0.0105;  // m, the suction cup's lip (assets/ur3.json)
constexpr int kCupRolls = 8;           // the cup is round: before it holds a block any roll will do
// how far the block may lie from the planned grip in the cup and the place
// still be reachable (TurnDef::place_check_margin)
constexpr double kPlaceYawMargin = 2.0 * std::numbers::pi / 180.0;  // rad
constexpr double kPlaceShiftMargin = 0.002;                           // m along the block
const Eigen::Vector3d kUp_W(0, 0, 1);

}  // namespace

double pull_length(const World& world, const TurnDef& def, const Eigen::Vector3d& push_dir_W,
                   const Eigen::Isometry3d& X_WB, double length) {
  // until the block's trailing end is beyond the tower's footprint by the clearance
  const Eigen::Vector3d tower_c(world.scene().pedestal_center.x(), world.scene().pedestal_center.y(), 0);
  const double trailing = (X_WB.translation() - tower_c).dot(push_dir_W) - 0.5 * length;
  return std::max(0.5 * world.tower().length + def.pull_clearance - trailing, 0.0);
}

TakePlan plan_take(const World& world, const TowerRules& rules, const TurnDef& def, const Eigen::Vector3d& push_dir_W,
                   const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& size) {
  TakePlan t;
  const Eigen::Vector3d end = X_WB.translation() + push_dir_W * (0.5 * size.x());
  const Eigen::Vector3d grip = end - push_dir_W * def.grip_inset + kUp_W * (0.5 * size.z());
  const Eigen::Vector3d tower_c(world.scene().pedestal_center.x(), world.scene().pedestal_center.y(), 0);
  // the cup must sit wholly beyond the tower's footprint, on the part that sticks out
  t.cup_out = (grip - tower_c).dot(push_dir_W) - kCupRadius - 0.5 * world.tower().length;
  t.end_out = (end - tower_c).dot(push_dir_W) - 0.5 * world.tower().length;
  t.grip_X_WT = tool_frame(grip + kUp_W * def.standoff, -kUp_W, push_dir_W, 0.0);
  t.lines = {-(kUp_W * def.hover + push_dir_W * def.approach_out), push_dir_W * pull_length(world, def, push_dir_W, X_WB, size.x()), kUp_W * (def.hover + def.lift_extra)};
  // the cup's roll fixes how the block hangs from the L-shaped tool, and
  // so where the wrist must be to place it: the rolls from which the next
  // slot (either way round) has an IK solution come first
  const Eigen::Isometry3d X_slot = rules.slot_pose(rules.next_placement());
  const AnalyticIk ik(world.model());
  const Eigen::Isometry3d X_BW = world.base_pose(ArmId::kStacker).inverse();
  const Eigen::Isometry3d X_FT = world.model().tool(world.scene().arms[arm_index(ArmId::kStacker)].tool).X_FT;
  // the cup comes down onto the end from above and outside, away from the
  // levels above the block
  const Eigen::Vector3d approach = kUp_W * def.hover + push_dir_W * def.approach_out;
  // the hover over the slot, either way round, reachable with the block at
  // X_TB in the cup
  const auto can_place = [&](const Eigen::Isometry3d& X_TB) {
    for (double turn : {0.0, std::numbers::pi}) {
      const Eigen::Isometry3d place =
          X_slot * Eigen::Isometry3d(Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ())) * X_TB.inverse();
      const AnalyticIkResult r = ik.solve(X_BW * translated(place, kUp_W * def.hover), X_FT);
      if (!def.place_check_margin && !r.solutions.empty()) return true;
      for (const IkSolution& s : r.solutions)
        if (!s.singular) return true;
    }
    return false;
  };
  // tier 0: the rolls that place with the margin; 1: those that place only
  // with the grip exactly as planned (with place_check_margin); 2: the rest
  std::array<std::vector<std::pair<Eigen::Isometry3d, Eigen::Isometry3d>>, 3> by_tier;  // hover, X_TB
  for (const Eigen::Isometry3d& hover : rolled(translated(t.grip_X_WT, approach), kCupRolls)) {
    const Eigen::Isometry3d X_TB = translated(hover, -approach).inverse() * X_WB;
    int tier = can_place(X_TB) ? 0 : 2;
    if (tier == 0 && def.place_check_margin) {
      // the block as the push and the grip may leave it in the cup
      bool margin = true;
      for (const double yaw : {-kPlaceYawMargin, kPlaceYawMargin})
        margin = margin && can_place(X_TB * Eigen::Isometry3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
      for (const double shift : {-kPlaceShiftMargin, kPlaceShiftMargin})
        margin = margin && can_place(X_TB * Eigen::Translation3d(shift, 0.0, 0.0));
      if (!margin) tier = 1;
    }
    by_tier[static_cast<size_t>(tier)].emplace_back(hover, X_TB);
  }
  for (int tier = 0; tier < 3; ++tier)
    for (const auto& [g, X_TB] : by_tier[static_cast<size_t>(tier)]) {
      t.goals.push_back(g);
      t.tiers.push_back(tier);
      t.held_X_TB.push_back(X_TB);
    }
  return t;
}

std::vector<Eigen::Isometry3d> approach_goals(const TakePlan& take) {
  std::vector<Eigen::Isometry3d> goals;
  if (take.tiers.empty()) return goals;
  const int best = *std::min_element(take.tiers.begin(), take.tiers.end());
  for (size_t g = 0; g < take.goals.size(); ++g)
    if (take.tiers[g] == best) goals.push_back(take.goals[g]);
  return goals;
}

}  // namespace jenga::game
