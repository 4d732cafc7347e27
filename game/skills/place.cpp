#include "game/skills/place.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "game/planning_scene.h"

namespace jenga::game {

namespace {

const Eigen::Vector3d kUp_W(0, 0, 1);
// m more between a placed block and its neighbours than the nominal gap:
// the tower is not where the nominal layout says to a fraction of a mm
constexpr double kPlaceGap = 0.001;
// m above the release pose from which the block comes down slowly, and how slowly (m/s)
constexpr double kSlowHeight = 0.005;
constexpr double kSlowSpeed = 0.02;

}  // namespace

Eigen::Isometry3d release_pose(const Eigen::Isometry3d& X_WS, double drop) { return translated(X_WS, kUp_W * drop); }

Eigen::Isometry3d placement_pose(const World& world, const TowerRules& rules, LevelSlot place,
                                 const Eigen::Vector3d& size, double extra_gap) {
  const Eigen::Isometry3d nominal = rules.slot_pose(place);
  std::vector<BlockState> below;
  for (int slot = 0; slot < kBlocksPerLevel; ++slot)
    if (const auto id = rules.block_at({place.level - 1, slot})) below.push_back(world.block(BlockId{*id}));
  if (below.empty()) return nominal;
  // the level below's long axis (u) is this level's across axis; this
  // level's long axis (a) keeps the nominal's sense
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  for (const BlockState& b : below) {
    Eigen::Vector3d x = b.X_WB.linear().col(0);
    x.z() = 0.0;
    u += x.dot(u) < 0.0 ? -x : x;
  }
  u.normalize();
  Eigen::Vector3d a = kUp_W.cross(u);
  if (a.dot(nominal.linear().col(0)) < 0.0) a = -a;
  // the level below's centre: its middle block if it has one, else the mean
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  if (const auto middle = rules.block_at({place.level - 1, 1})) {
    c = world.block(BlockId{*middle}).X_WB.translation();
  } else {
    for (const BlockState& b : below) c += b.X_WB.translation();
    c /= static_cast<double>(below.size());
  }
  // the top of the level below: its highest top face
  double top = -1e9;
  for (const BlockState& b : below) top = std::max(top, b.X_WB.translation().z() + 0.5 * b.size.z());
  // across: beside the nearest neighbour of its level where there is one,
  // else where the nominal slot lies from the nominal middle, from the centre
  const Eigen::Vector3d p_nominal = nominal.translation();
  const auto nominal_u = [&](int slot) { return rules.slot_pose({place.level, slot}).translation().dot(u); };
  double across = c.dot(u) + p_nominal.dot(u) - nominal_u(1);
  for (int d = 1; d < kBlocksPerLevel; ++d) {
    std::optional<int> neighbour;
    for (int s : {place.slot - d, place.slot + d})
      if (!neighbour && s >= 0 && s < kBlocksPerLevel && rules.block_at({place.level, s})) neighbour = s;
    if (!neighbour) continue;
    const BlockState nb = world.block(BlockId{*rules.block_at({place.level, *neighbour})});
    const double side = p_nominal.dot(u) > nominal_u(*neighbour) ? 1.0 : -1.0;  // from the neighbour to the slot
    const double pitch = size.y() + world.tower().lateral_gap + extra_gap;
    const double first = 0.5 * (nb.size.y() + size.y()) + world.tower().lateral_gap + extra_gap;
    across = nb.X_WB.translation().dot(u) + side * (first + (d - 1) * pitch);
    break;
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = a;
  X.linear().col(1) = kUp_W.cross(a);
  X.linear().col(2) = kUp_W;
  X.translation() = a * c.dot(a) + u * across + kUp_W * (top + 0.5 * size.z());
  return X;
}

Eigen::Isometry3d carry_release_pose(const World& world, const TowerRules& rules, LevelSlot place,
                                     const Eigen::Vector3d& size, double drop) {
  return release_pose(placement_pose(world, rules, place, size, kPlaceGap), drop);
}

PlacementError placement_error(const Eigen::Isometry3d& X_WS, const Eigen::Isometry3d& X_WB) {
  PlacementError e;
  const Eigen::Vector3d d = X_WB.translation() - X_WS.translation();
  e.lateral = std::hypot(d.x(), d.y());
  e.vertical = d.z();
  const Eigen::Vector3d x0 = X_WS.linear().col(0), x1 = X_WB.linear().col(0);
  const double c = std::abs(x0.x() * x1.x() + x0.y() * x1.y()) /
                   std::max(1e-12, std::hypot(x0.x(), x0.y()) * std::hypot(x1.x(), x1.y()));
  e.yaw = std::acos(std::min(1.0, c));
  return e;
}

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
  const BlockState b = world_.block(BlockId{block_});
  slot_X_WS_ = placement_pose(world_, rules_, *target_, b.size, kPlaceGap);
  const Eigen::Isometry3d X_WR = release_pose(slot_X_WS_, def_.place_drop);
  const WorldSnapshot snap = world_.snapshot();
  const ArmSnapshot& st = snap.arms[arm_index(ArmId::kStacker)];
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
  // (planned again after a wait for the other arm: the part under way)
  if (slow_started_) return lower_slowly();
  return planner_.plan_line(ArmId::kStacker, translated(place_X_WT_, kUp_W * kSlowHeight), def_.cartesian_speed,
                            "lower the block over its slot", {block_});
}

std::optional<SkillError> PlaceSkill::lower_slowly() {
  slow_started_ = true;
  return planner_.plan_line(ArmId::kStacker, place_X_WT_, std::min(kSlowSpeed, def_.cartesian_speed),
                            "lower the block into its slot", {block_});
}

void PlaceSkill::release() { world_.set_suction(ArmId::kStacker, false); }

void PlaceSkill::land() { rules_.place(block_, *target_); }

std::optional<SkillError> PlaceSkill::rise() {
  const Eigen::Isometry3d X_WT = world_.snapshot().arms[arm_index(ArmId::kStacker)].X_WT;
  const std::set<uint32_t> skip = blocks_in_levels(rules_, target_->level - 1, target_->level, block_);
  auto error = planner_.plan_line(ArmId::kStacker, translated(X_WT, kUp_W * def_.hover), def_.cartesian_speed,
                                  "rise from the tower", skip);
  if (error && error->code != kWaitForOtherArm) {
    // a straight rise can meet a joint limit on the way (the wrist near the
    // end of its turn): a third of it, and home from there
    // (and if even that leaves the limits, the way home starts from here)
    const auto short_error = planner_.plan_line(ArmId::kStacker, translated(X_WT, kUp_W * (def_.hover / 3)),
                                                def_.cartesian_speed, "rise a little from the tower", skip);
    if (!short_error || short_error->code != kWaitForOtherArm) error.reset();
  }
  return error;
}

}  // namespace jenga::game
