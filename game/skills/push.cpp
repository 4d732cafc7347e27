#include "game/skills/push.h"

#include <algorithm>

namespace jenga::game {

namespace {

constexpr int kStickRolls = 8;  // the stick is round: any roll about its axis will do
const Eigen::Vector3d kUp_W(0, 0, 1);

}  // namespace

PushLine push_line(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& size, const Eigen::Vector3d& p_W_pusher,
                   const Eigen::Vector3d& p_W_stacker) {
  PushLine line;
  Eigen::Vector3d axis = X_WB.linear().col(0);
  axis.z() = 0.0;
  axis.normalize();
  const Eigen::Vector3d across = p_W_stacker - p_W_pusher;
  if (axis.dot(across) < 0) axis = -axis;
  line.dir_W = axis;
  line.block_W = X_WB.translation();
  line.contact_W = line.block_W - line.dir_W * (0.5 * size.x());
  return line;
}

double push_depth_for(const TurnDef& def, double far_out) {
  constexpr double kMaxRecess = 0.012;  // m
  return def.push_depth + std::clamp(-far_out, 0.0, kMaxRecess);
}

PushLine tower_push_line(const World& world, const TurnDef& def, const BlockState& b) {
  PushLine line = push_line(b.X_WB, b.size, world.base_pose(ArmId::kPusher).translation(),
                            world.base_pose(ArmId::kStacker).translation());
  // a block lying recessed is pushed further, to stick out as far as any
  const Eigen::Vector3d tower_c(world.scene().pedestal_center.x(), world.scene().pedestal_center.y(), 0);
  const Eigen::Vector3d far_end = line.block_W + line.dir_W * (0.5 * b.size.x());
  line.depth = push_depth_for(def, (far_end - tower_c).dot(line.dir_W) - 0.5 * world.tower().length);
  return line;
}

Eigen::Isometry3d pre_push_pose(const PushLine& line, double clearance) {
  const Eigen::Vector3d p0 = line.contact_W - line.dir_W * clearance;
  return tool_frame(p0, line.dir_W, kUp_W, 0.0);
}

std::vector<Eigen::Vector3d> push_follow_up(const PushLine& line, double clearance, double depth) {
  const Eigen::Vector3d push = line.dir_W * (clearance + depth);
  return {push, -push};
}

Eigen::Isometry3d push_to(Eigen::Isometry3d X_WT, const PushLine& line, double depth) {
  X_WT.translation() = line.contact_W + line.dir_W * depth;
  return X_WT;
}

Eigen::Isometry3d push_back_off(Eigen::Isometry3d X_WT, const PushLine& line, double clearance) {
  X_WT.translation() = line.contact_W - line.dir_W * clearance;
  return X_WT;
}

double tight_threshold(const TurnDef& def, int top_level, int level) {
  return std::min(def.tight_force + def.tight_force_per_level * (top_level - level), def.tight_force_max);
}

double low_pass(double filtered, double raw, double dt, double tau) {
  return filtered + (raw - filtered) * std::min(1.0, dt / tau);
}

PushSkill::PushSkill(World& world, SkillPlanner& planner, const TurnDef& def, uint32_t block, const PushLine& line,
                     std::set<uint32_t> skip, double tight_threshold)
    : world_(world),
      planner_(planner),
      def_(def),
      block_(block),
      line_(line),
      skip_(std::move(skip)),
      tight_threshold_(tight_threshold) {}

std::optional<SkillError> PushSkill::approach() {
  // the push and the retreat follow in straight lines
  FreeMoveRequest move;
  move.goals = rolled(pre_push_pose(line_, def_.approach_clearance), kStickRolls);
  move.what = "reach the block's end face";
  move.follow_up = push_follow_up(line_, def_.approach_clearance, line_.depth);
  move.line_skip = {block_};
  return planner_.plan_free(ArmId::kPusher, move);
}

std::optional<SkillError> PushSkill::probe() {
  // the tower is watched from here on: every block but the one pushed
  if (!watch_.armed()) watch_.arm(world_, {block_});
  // aim with the tool orientation the approach ended in (the roll that planned)
  const Eigen::Isometry3d end = push_to(world_.snapshot().arms[arm_index(ArmId::kPusher)].X_WT, line_, def_.tight_window);
  return planner_.plan_line(ArmId::kPusher, end, def_.push_speed, "push the block", skip_);
}

std::optional<SkillError> PushSkill::push_out() {
  const Eigen::Isometry3d end = push_to(world_.snapshot().arms[arm_index(ArmId::kPusher)].X_WT, line_, line_.depth);
  return planner_.plan_line(ArmId::kPusher, end, def_.push_speed_out, "push the block out", skip_);
}

std::optional<SkillError> PushSkill::back_off() {
  const Eigen::Isometry3d back =
      push_back_off(world_.snapshot().arms[arm_index(ArmId::kPusher)].X_WT, line_, def_.approach_clearance);
  return planner_.plan_line(ArmId::kPusher, back, def_.cartesian_speed, "back out", skip_);
}

std::optional<SkillError> PushSkill::clear() {
  cleared_ = true;
  return planner_.plan_home(ArmId::kPusher);
}

PushVerdict PushSkill::watch(bool probing) {
  // the force is judged low-passed (kForceTau)
  constexpr double kForceTau = 0.1;  // s
  const double raw = world_.tool_force(ArmId::kPusher).norm();
  filtered_force_ = low_pass(filtered_force_, raw, world_.dt(), kForceTau);
  const double force = filtered_force_;
  peak_force_ = std::max(peak_force_, force);
  const Eigen::Vector3d tip = world_.tool_pose(ArmId::kPusher).translation();
  const double travel = (tip - line_.contact_W).dot(line_.dir_W);  // > 0 once the stick is in contact
  distance_ = (world_.block(BlockId{block_}).X_WB.translation() - line_.block_W).dot(line_.dir_W);
  if ((travel < def_.tight_window && force > tight_threshold_) || force > def_.abort_force) {
    tight_ = true;
    return PushVerdict::kTight;
  }
  // a careful player stops when the tower moves
  const WatchLimits limits{def_.watch_moved, def_.watch_tilt};
  const Disturbance d = watch_.worst(world_, limits);
  if (TowerWatch::too_much(d, limits)) {
    risky_ = d;
    return PushVerdict::kRisky;
  }
  // the probe is through the window: the block gave; then the rest
  if (planner_.motion_done(ArmId::kPusher)) return probing ? PushVerdict::kGave : PushVerdict::kDone;
  return PushVerdict::kUnderWay;
}

}  // namespace jenga::game
