#include "game/skills/take_skill.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "game/skills/place.h"
#include "game/skills/take.h"
#include "planners/cartesian.h"

namespace jenga::game {

namespace {

const Eigen::Vector3d kUp_W(0, 0, 1);
// m: a block that moved this far while the block in play was pulled came along with it
constexpr double kDraggedAlong = 0.001;
// m a pull is cut short by, once or twice, when its end cannot be done (TurnDef::pull_can_shorten)
constexpr double kPullCut = 0.004;

}  // namespace

bool can_carry_from(const SkillPlanner& planner, const TurnDef& def, uint32_t block, const Eigen::Isometry3d& X_WR,
                    const TakePlan& take, size_t goal) {
  for (const Eigen::Isometry3d& hover : carry_goals(X_WR, take.held_X_TB[goal], take.goals[goal], def.hover))
    if (planner.reachable(ArmId::kStacker, hover, carry_follow_up(def.hover), {block}, false)) return true;
  return false;
}

std::vector<Eigen::Isometry3d> take_goals(const SkillPlanner& planner, const World& world,
                                          const TowerRules& rules_after, const TurnDef& def, uint32_t block,
                                          const Eigen::Vector3d& size, const TakePlan& take) {
  std::vector<Eigen::Isometry3d> goals = approach_goals(take);
  if (!def.take_checks_carry || goals.empty()) return goals;
  std::vector<Eigen::Isometry3d> clear;
  const Eigen::Isometry3d X_WR =
      carry_release_pose(world, rules_after, rules_after.next_placement(), size, def.place_drop);
  const int best = *std::min_element(take.tiers.begin(), take.tiers.end());
  for (size_t g = 0; g < take.goals.size(); ++g)
    if (take.tiers[g] == best && can_carry_from(planner, def, block, X_WR, take, g))
      clear.push_back(take.goals[g]);
  return clear.empty() ? goals : clear;
}

bool can_take_pushed(const SkillPlanner& planner, const World& world, const TowerRules& rules_after,
                     const TurnDef& def, uint32_t block, const BlockState& b, const Eigen::Vector3d& push_dir_W,
                     double depth, const std::set<uint32_t>& line_skip) {
  // where the block's end will be is known to a few mm (it slides on after
  // the stick stops): the take must work from either end of that range
  bool takeable = true;
  const Eigen::Isometry3d X_WR =
      carry_release_pose(world, rules_after, rules_after.next_placement(), b.size, def.place_drop);
  for (double slide : {0.0, def.push_slide}) {
    Eigen::Isometry3d pushed = b.X_WB;
    pushed.translation() += push_dir_W * (depth + slide);
    const TakePlan take = plan_take(world, rules_after, def, push_dir_W, pushed, b.size);
    // (the pull and the lift carry the block: checked with it in the cup)
    const FollowUpGrip grip{1, block, pushed, b.size};
    bool any = false;
    for (size_t g = 0; g < take.goals.size() && !any; ++g)
      any = take.tiers[g] == 0 && planner.reachable(ArmId::kStacker, take.goals[g], take.lines, line_skip, false, grip) &&
            (!def.take_checks_carry || can_carry_from(planner, def, block, X_WR, take, g));
    takeable = takeable && any;
    if (!takeable) break;
  }
  return takeable;
}

std::optional<SkillError> can_approach_pushed(const SkillPlanner& planner, const World& world,
                                              const TowerRules& rules_after, const TurnDef& def, uint32_t block,
                                              const BlockState& b, const Eigen::Vector3d& push_dir_W, double depth,
                                              const std::set<uint32_t>& line_skip) {
  Eigen::Isometry3d pushed = b.X_WB;
  pushed.translation() += push_dir_W * depth;
  const TakePlan t = plan_take(world, rules_after, def, push_dir_W, pushed, b.size);
  FreeMoveRequest move;
  move.goals = take_goals(planner, world, rules_after, def, block, b.size, t);
  move.what = "reach the protruding end";
  move.follow_up = t.lines;
  move.line_skip = line_skip;
  move.skip = {block};  // (it is not yet where it will be)
  move.grip = FollowUpGrip{1, block, pushed, b.size};
  return planner.can_plan_free(ArmId::kStacker, move, world.scene().arms[arm_index(ArmId::kPusher)].q_home);
}

std::optional<std::string> pushed_astray(const Eigen::Isometry3d& X_WB0, const Eigen::Isometry3d& X_WB,
                                         const Eigen::Vector3d& push_dir_W, double depth, double slide) {
  constexpr double kTurn = 2.0 * M_PI / 180.0;  // rad
  constexpr double kSideways = 0.0015;          // m
  constexpr double kAlong = 0.002;              // m short of or past the planned range
  const double turned = Eigen::AngleAxisd(X_WB0.linear().transpose() * X_WB.linear()).angle();
  const Eigen::Vector3d moved = X_WB.translation() - X_WB0.translation();
  const double along = moved.dot(push_dir_W);  // (the push is horizontal)
  const double vertical = moved.z();
  const double sideways = (moved - along * push_dir_W - vertical * Eigen::Vector3d::UnitZ()).norm();
  const bool off_range = along < depth - kAlong || along > depth + slide + kAlong;
  if (turned <= kTurn && sideways <= kSideways && std::abs(vertical) <= kSideways && !off_range) return std::nullopt;
  auto fixed1 = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    return std::string(buf);
  };
  std::vector<std::string> parts;
  if (turned > kTurn) parts.push_back("turned it " + fixed1(turned * 180.0 / M_PI) + " degrees");
  if (sideways > kSideways) parts.push_back("moved it " + fixed1(sideways * 1000.0) + " mm sideways");
  if (std::abs(vertical) > kSideways)
    parts.push_back((vertical < 0 ? "dropped it " : "lifted it ") + fixed1(std::abs(vertical) * 1000.0) + " mm");
  if (off_range)
    parts.push_back("left it " + fixed1(along * 1000.0) + " mm out where " + fixed1(depth * 1000.0) + "-" +
                    fixed1((depth + slide) * 1000.0) + " mm was planned");
  std::string out = parts[0];
  for (size_t i = 1; i < parts.size(); ++i) out += (i + 1 == parts.size() ? " and " : ", ") + parts[i];
  return out;
}

std::optional<double> support_reach(const World& world, const TowerRules& rules, uint32_t block,
                                    const Eigen::Vector3d& push_dir_W) {
  const auto at = rules.slot_of(block);
  if (!at || at->level == 0) return std::nullopt;
  const Eigen::Vector3d c = world.block(BlockId{block}).X_WB.translation();
  std::optional<double> reach;
  for (int slot = 0; slot < kBlocksPerLevel; ++slot) {
    const auto below = rules.block_at({at->level - 1, slot});
    if (!below) continue;
    const BlockState b = world.block(BlockId{*below});
    const Eigen::Matrix3d& R = b.X_WB.linear();
    const double half = 0.5 * (std::abs(R.col(0).dot(push_dir_W)) * b.size.x() +
                                std::abs(R.col(1).dot(push_dir_W)) * b.size.y() +
                                std::abs(R.col(2).dot(push_dir_W)) * b.size.z());
    const double edge = (b.X_WB.translation() - c).dot(push_dir_W) + half;
    reach = reach ? std::max(*reach, edge) : edge;
  }
  return reach;
}

TakeSkill::TakeSkill(World& world, SkillPlanner& planner, const TowerRules& rules, const TurnDef& def, uint32_t block,
                     const Eigen::Vector3d& push_dir_W, std::set<uint32_t> skip)
    : world_(world),
      planner_(planner),
      rules_(rules),
      def_(def),
      block_(block),
      push_dir_W_(push_dir_W),
      skip_(std::move(skip)) {}

std::optional<SkillError> TakeSkill::approach() {
  const BlockState b = world_.block(BlockId{block_});
  const TakePlan t = plan_take(world_, rules_, def_, push_dir_W_, b.X_WB, b.size);
  if (t.cup_out < 0)
    return SkillError{"not_out", "the block sticks out only " + std::to_string(std::lround(t.end_out * 1000)) +
                                     " mm: not enough for the cup"};
  grip_X_WT_ = t.grip_X_WT;
  // the lines are checked as they will be run: the cup works right beside
  // the levels next to the block (physics has them)
  // (the pull and the lift carry the block: checked with it in the cup)
  FreeMoveRequest move;
  move.goals = take_goals(planner_, world_, rules_, def_, block_, b.size, t);
  move.what = "reach the protruding end";
  move.follow_up = t.lines;
  move.line_skip = skip_;
  move.grip = FollowUpGrip{1, block_, b.X_WB, b.size};
  auto error = planner_.plan_free(ArmId::kStacker, move);
  if (!error) started_ = true;
  return error;
}

std::optional<SkillError> TakeSkill::descend() {
  Eigen::Isometry3d down = world_.snapshot().arms[arm_index(ArmId::kStacker)].X_WT;
  down.translation() = grip_X_WT_.translation();
  return planner_.plan_line(ArmId::kStacker, down, def_.cartesian_speed, "descend onto the block", skip_);
}

void TakeSkill::grip() { world_.set_suction(ArmId::kStacker, true); }

GripVerdict TakeSkill::watch_grip(double t, uint32_t* held) const {
  const auto h = world_.held_block(ArmId::kStacker);
  if (h && h->index == block_) return GripVerdict::kHeld;
  if (h) {
    *held = h->index;
    return GripVerdict::kOther;
  }
  if (t > def_.grip_timeout && !pressed_) return GripVerdict::kPress;
  if (t > def_.grip_timeout && planner_.motion_done(ArmId::kStacker)) return GripVerdict::kMissed;
  return GripVerdict::kWaiting;
}

std::optional<SkillError> TakeSkill::press() {
  pressed_ = true;
  Eigen::Isometry3d lower = world_.tool_pose(ArmId::kStacker);
  lower.translation() -= kUp_W * def_.grip_retry_drop;
  return planner_.plan_line(ArmId::kStacker, lower, 0.25 * def_.cartesian_speed, "press the cup onto the block", skip_);
}

std::optional<SkillError> TakeSkill::pull() {
  pulled_ = true;
  pull_watch_.arm(world_, {block_});
  Eigen::Isometry3d out = world_.snapshot().arms[arm_index(ArmId::kStacker)].X_WT;
  pull_start_X_WT_ = out;
  const BlockState b = world_.block(BlockId{block_});
  const double length = pull_length(world_, def_, push_dir_W_, b.X_WB, b.size.x());
  auto error = planner_.plan_line(ArmId::kStacker, translated(out, push_dir_W_ * length), def_.pull_speed,
                                  "pull the block out", skip_);
  if (!error || !def_.pull_can_shorten) return error;
  // (SkillPlanner::plan_line's codes: "line_" and the planner's status)
  const auto is = [&](planners::CartesianStatus st) { return error->code == std::string("line_") + planners::to_string(st); };
  if (!is(planners::CartesianStatus::kJump) && !is(planners::CartesianStatus::kJointLimit) &&
      !is(planners::CartesianStatus::kSingular))
    return error;
  // the end of the line is what the arm cannot do: a little shorter, the
  // block still clear of the footprint by most of the clearance
  for (const double cut : {kPullCut, 2 * kPullCut}) {
    if (cut > 0.5 * def_.pull_clearance || cut >= length) break;
    auto shorter = planner_.plan_line(ArmId::kStacker, translated(out, push_dir_W_ * (length - cut)), def_.pull_speed,
                                      "pull the block out", skip_);
    if (!shorter) return std::nullopt;
    if (shorter->code == kWaitForOtherArm) return shorter;
  }
  return error;
}

std::optional<Disturbance> TakeSkill::pull_disturbed() const {
  if (!def_.watch_pull || !pull_watch_.armed()) return std::nullopt;
  const WatchLimits limits{std::max(def_.watch_moved, def_.watch_pull_moved), def_.watch_tilt};
  const Disturbance d = pull_watch_.worst(world_, limits);
  if (!TowerWatch::too_much(d, limits)) return std::nullopt;
  return d;
}

std::optional<SkillError> TakeSkill::put_back() {
  pulled_ = false;
  std::set<uint32_t> skip = skip_;
  skip.merge(pull_watch_.moved_more_than(world_, kDraggedAlong));
  return planner_.plan_line(ArmId::kStacker, pull_start_X_WT_, def_.pull_speed, "put the block back", skip);
}

std::optional<SkillError> TakeSkill::lift() {
  // up, higher than the hover: the carry starts with the tool and the
  // block clear of the levels above (they may have been dragged out a few mm)
  const Eigen::Isometry3d up = translated(world_.snapshot().arms[arm_index(ArmId::kStacker)].X_WT,
                                          kUp_W * (def_.hover + def_.lift_extra));
  return planner_.plan_line(ArmId::kStacker, up, def_.cartesian_speed, "lift the block", skip_);
}

}  // namespace jenga::game
