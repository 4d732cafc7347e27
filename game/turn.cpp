#include "game/turn.h"

#include <cmath>
#include <numbers>

#include "game/planning_scene.h"
#include "game/skills/take.h"
#include "planners/cartesian.h"
#include "planners/planner.h"
#include "planners/two_arm.h"

namespace jenga::game {

namespace {

constexpr double kReleaseWait = 0.2;      // s with the suction off before retreating
constexpr int kStickRolls = 8;  // the stick is round: any roll about its axis will do
// the stick force is low-passed over this time before it is judged: the
// first touch is an impact spike that says nothing about how tight a block is
constexpr double kForceTau = 0.1;  // s
const Eigen::Vector3d kUp_W(0, 0, 1);

// the blocks the rules have in levels lo..hi, and `block`
std::set<uint32_t> blocks_in_levels(const TowerRules& rules, int lo, int hi, uint32_t block) {
  std::set<uint32_t> out = {block};
  for (int level = lo; level <= hi; ++level)
    for (int slot = 0; slot < kBlocksPerLevel; ++slot)
      if (const auto id = rules.block_at({level, slot})) out.insert(*id);
  return out;
}

}  // namespace

const char* to_string(Phase p) {
  switch (p) {
    case Phase::kIdle: return "idle";
    case Phase::kPusherApproach: return "approaching";
    case Phase::kPushing: return "pushing";
    case Phase::kPushingOut: return "pushing out";
    case Phase::kPusherClear: return "clearing";
    case Phase::kPusherRetract: return "retracting";
    case Phase::kStackerApproach: return "approaching";
    case Phase::kStackerDescend: return "descending";
    case Phase::kGripping: return "gripping";
    case Phase::kPulling: return "pulling";
    case Phase::kLifting: return "lifting";
    case Phase::kCarrying: return "carrying";
    case Phase::kPlacing: return "placing";
    case Phase::kReleasing: return "releasing";
    case Phase::kStackerRetreat: return "returning";
    case Phase::kRecovering: return "recovering";
    case Phase::kSettling: return "settling";
    case Phase::kDone: return "done";
  }
  return "unknown";
}

ArmId phase_arm(Phase p) {
  const bool pusher = p == Phase::kPusherApproach || p == Phase::kPushing || p == Phase::kPushingOut ||
                      p == Phase::kPusherRetract || p == Phase::kPusherClear;
  return pusher ? ArmId::kPusher : ArmId::kStacker;
}

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kStanding: return "standing";
    case Outcome::kTight: return "tight";
    case Outcome::kFallen: return "fallen";
    case Outcome::kFailed: return "failed";
  }
  return "unknown";
}

Turn::Turn(World& world, TowerRules& rules, const planners::ArmSpheres& pusher_spheres,
           const planners::ArmSpheres& stacker_spheres, const TurnDef& def, uint32_t block, uint64_t seed,
           ArmSchedule* schedule, bool queued)
    : world_(world),
      rules_(rules),
      def_(def),
      planner_(world, pusher_spheres, stacker_spheres, def, seed, schedule) {
  if (queued) planner_.set_owns(ArmId::kStacker, false);
  result_.block = block;
  result_.start_time = world.time();
  const auto from = rules.slot_of(block);
  if (!from) throw std::invalid_argument("turn: block " + std::to_string(block) + " is not in the tower");
  result_.from = *from;
  rules_.take(block);

  // push along the block's long axis, away from the pusher (toward the stacker)
  const BlockState b = world.block(BlockId{block});
  Eigen::Vector3d axis = b.X_WB.linear().col(0);
  axis.z() = 0.0;
  axis.normalize();
  const Eigen::Vector3d across =
      world.base_pose(ArmId::kStacker).translation() - world.base_pose(ArmId::kPusher).translation();
  if (axis.dot(across) < 0) axis = -axis;
  push_dir_W_ = axis;
  block_start_W_ = b.X_WB.translation();
  contact_W_ = block_start_W_ - push_dir_W_ * (0.5 * b.size.x());
  // the stick slides between the levels above and below, and the cup works
  // right beside them: their blocks are not obstacles for the straight push,
  // retreat, descent and pull (physics has them)
  push_skip_ = blocks_in_levels(rules, result_.from.level - 1, result_.from.level + 1, block);
  tight_threshold_ = std::min(def.tight_force + def.tight_force_per_level * (rules.top_level() - result_.from.level),
                              def.tight_force_max);
  // plan the whole turn before touching the tower: once pushed out, can the
  // stacker take the block (grip, pull, lift) and place it? Otherwise the
  // block would be left sticking out. Where its end will be is known to a
  // few mm (it slides on after the stick stops): the take must work from
  // either end of that range (for a queued push: into the slot after the
  // one the block before is carried to)
  bool takeable = true;
  for (double slide : {0.0, def.push_slide}) {
    Eigen::Isometry3d pushed = b.X_WB;
    pushed.translation() += push_dir_W_ * (def_.push_depth + slide);
    const TakePlan take = plan_take(world_, rules_, def_, push_dir_W_, pushed, b.size);
    // (the pull and the lift carry the block: checked with it in the cup)
    const FollowUpGrip grip{1, block, pushed, b.size};
    bool any = false;
    for (size_t g = 0; g < take.goals.size() && !any; ++g)
      any = take.tiers[g] == 0 &&
            planner_.reachable(ArmId::kStacker, take.goals[g], take.lines, push_skip_, false, grip);
    takeable = takeable && any;
    if (!takeable) break;
  }
  if (!takeable) {
    // nothing has moved: the block goes back in the books and no arm is commanded
    refusal_ = "the stacker could not take block " + std::to_string(block) +
               " once pushed out (no pose over its end from which it can pull, lift and then place it): "
               "choose another";
    rules_.place(block, result_.from);
    phase_ = Phase::kDone;
    return;
  }
  enter(Phase::kPusherApproach);
}

bool Turn::takes_queued_push() const {
  const bool carrying = phase_ >= Phase::kCarrying && phase_ <= Phase::kSettling && phase_ != Phase::kRecovering;
  return carrying && owns(ArmId::kPusher) && motion_done(ArmId::kPusher);
}

void Turn::abort(const std::string& reason) {
  if (phase_ == Phase::kDone) return;
  result_.failure = "game_over";
  finish(Outcome::kFailed, reason);
}

ArmActivity Turn::activity(ArmId arm) const {
  ArmActivity a;
  const bool pusher_phase = phase_arm(phase_) == ArmId::kPusher;
  const bool settling = phase_ == Phase::kSettling;
  if (settling) {
    a.phase = "settling";
  } else if ((arm == ArmId::kPusher) == pusher_phase && phase_ != Phase::kDone && phase_ != Phase::kIdle) {
    a.phase = waiting_ ? "waiting" : to_string(phase_);
  } else if (planner_.motion(arm).active) {
    a.phase = "moving";
  }
  a.force = tool_force(arm);
  return a;
}

double Turn::tool_force(ArmId arm) const { return world_.tool_force(arm).norm(); }

void Turn::before_step() { planner_.before_step(); }

void Turn::fail(const std::string& failure, const std::string& reason) {
  // a failure with the stacker at the tower: it lets go and backs off
  // before the turn ends, so that the next turn does not start with the cup
  // among the blocks
  const bool at_tower = phase_ >= Phase::kStackerDescend && phase_ <= Phase::kStackerRetreat;
  if (at_tower && phase_ != Phase::kRecovering) {
    recover_failure_ = failure;
    recover_reason_ = reason;
    enter(Phase::kRecovering);
    return;
  }
  result_.failure = failure;
  finish(Outcome::kFailed, reason);
}

void Turn::finish(Outcome outcome, const std::string& reason) {
  result_.outcome = outcome;
  result_.reason = reason;
  result_.end_time = world_.time();
  // the block goes back to its place in the books, unless it was placed or
  // had already left the tower (pulled out): then it is out of the game
  if (rules_.in_play(result_.block)) {
    if (pulled_) rules_.discard(result_.block);
    else rules_.place(result_.block, result_.from);
  }
  if (owns(ArmId::kStacker) && world_.suction_on(ArmId::kStacker)) world_.set_suction(ArmId::kStacker, false);
  planner_.hold_all();  // the arms hold where they are
  phase_ = Phase::kDone;
}

bool Turn::check(const std::optional<SkillError>& error) {
  if (!error) return true;
  if (error->code == kWaitForOtherArm) waiting_ = true;
  else fail(error->code, error->message);
  return false;
}

bool Turn::plan_free(ArmId arm, const std::vector<Eigen::Isometry3d>& goals, const std::string& what,
                     const std::vector<Eigen::Vector3d>& follow_up, const std::vector<Capsule>& attached,
                     const std::set<uint32_t>& skip) {
  FreeMoveRequest move;
  move.goals = goals;
  move.what = what;
  move.follow_up = follow_up;
  move.attached = attached;
  move.skip = skip;
  move.line_skip = {result_.block};
  return check(planner_.plan_free(arm, move, &last_goal_));
}

bool Turn::plan_home(ArmId arm, const std::vector<Capsule>& attached) {
  return check(planner_.plan_home(arm, attached));
}

bool Turn::plan_line(ArmId arm, const Eigen::Isometry3d& X_WT, double speed, const std::string& what,
                     const std::set<uint32_t>& skip, const std::vector<Capsule>& attached) {
  return check(planner_.plan_line(arm, X_WT, speed, what, skip, attached));
}

std::optional<SkillError> Turn::start_stacker_approach() {
  const BlockState b = world_.block(BlockId{result_.block});
  const TakePlan t = plan_take(world_, rules_, def_, push_dir_W_, b.X_WB, b.size);
  if (t.cup_out < 0)
    return SkillError{"not_out", "the block sticks out only " + std::to_string(std::lround(t.end_out * 1000)) +
                                     " mm: not enough for the cup"};
  grip_X_WT_ = t.grip_X_WT;
  // only the cup rolls from which the next slot is reachable, if there are
  // any: a block taken with another could not be placed
  std::vector<Eigen::Isometry3d> goals;
  for (size_t g = 0; g < t.goals.size(); ++g)
    if (t.tiers[g] == 0) goals.push_back(t.goals[g]);
  if (goals.empty()) goals = t.goals;
  // the lines are checked as they will be run: the cup works right beside
  // the levels next to the block (physics has them)
  // (the pull and the lift carry the block: checked with it in the cup)
  FreeMoveRequest move;
  move.goals = std::move(goals);
  move.what = "reach the protruding end";
  move.follow_up = t.lines;
  move.line_skip = push_skip_;
  move.grip = FollowUpGrip{1, result_.block, b.X_WB, b.size};
  return planner_.plan_free(ArmId::kStacker, move, &last_goal_);
}

void Turn::enter(Phase p) {
  // (a phase planned again after a wait for the other arm is still the same phase)
  const bool again = phase_ == p;
  phase_ = p;
  phase_start_ = world_.time();
  if (!again) result_.phases.emplace_back(p, phase_start_);
  const WorldSnapshot snap = world_.snapshot();
  switch (p) {
    case Phase::kPusherApproach: {
      const Eigen::Vector3d p0 = contact_W_ - push_dir_W_ * def_.approach_clearance;
      pre_push_X_WT_ = tool_frame(p0, push_dir_W_, kUp_W, 0.0);
      // the push and the retreat follow in straight lines
      const Eigen::Vector3d push = push_dir_W_ * (def_.approach_clearance + def_.push_depth);
      plan_free(ArmId::kPusher, rolled(pre_push_X_WT_, kStickRolls), "reach the block's end face", {push, -push});
      break;
    }
    case Phase::kPushing: {
      // aim with the tool orientation the approach ended in (the roll that planned)
      // first the probe: slowly through the window in which "tight" is
      // judged; then, if the block gives, the rest of the push faster
      Eigen::Isometry3d end = snap.arms[arm_index(ArmId::kPusher)].X_WT;
      end.translation() = contact_W_ + push_dir_W_ * def_.tight_window;
      plan_line(ArmId::kPusher, end, def_.push_speed, "push the block", push_skip_);
      break;
    }
    case Phase::kPushingOut: {
      Eigen::Isometry3d end = snap.arms[arm_index(ArmId::kPusher)].X_WT;
      end.translation() = contact_W_ + push_dir_W_ * def_.push_depth;
      plan_line(ArmId::kPusher, end, def_.push_speed_out, "push the block out", push_skip_);
      break;
    }
    case Phase::kPusherRetract: {
      Eigen::Isometry3d back = snap.arms[arm_index(ArmId::kPusher)].X_WT;
      back.translation() = contact_W_ - push_dir_W_ * def_.approach_clearance;
      if (!plan_line(ArmId::kPusher, back, def_.cartesian_speed, "back out", push_skip_)) break;
      if (pending_outcome_ == Outcome::kTight || !owns(ArmId::kStacker)) break;
      // the stacker sets off while the pusher backs out, unless their timed
      // motions would meet (the planner checks them against each other); if
      // it cannot now, it sets off once the pusher is out of the way
      stacker_prestarted_ = !start_stacker_approach();
      break;
    }
    case Phase::kStackerApproach: {
      // first with the pusher where it backed out to; if the stacker cannot
      // take the block so, the pusher goes home and the stacker tries again
      if (stacker_prestarted_) break;
      const auto error = start_stacker_approach();
      if (error && error->code != kWaitForOtherArm && !pusher_cleared_) enter(Phase::kPusherClear);
      else check(error);
      break;
    }
    case Phase::kPusherClear:
      pusher_cleared_ = true;
      plan_home(ArmId::kPusher);
      break;
    case Phase::kStackerDescend: {
      Eigen::Isometry3d down = snap.arms[arm_index(ArmId::kStacker)].X_WT;
      down.translation() = grip_X_WT_.translation();
      plan_line(ArmId::kStacker, down, def_.cartesian_speed, "descend onto the block", push_skip_);
      break;
    }
    case Phase::kGripping:
      world_.set_suction(ArmId::kStacker, true);
      break;
    case Phase::kPulling: {
      pulled_ = true;
      Eigen::Isometry3d out = snap.arms[arm_index(ArmId::kStacker)].X_WT;
      const BlockState b = world_.block(BlockId{result_.block});
      out.translation() += push_dir_W_ * pull_length(world_, def_, push_dir_W_, b.X_WB, b.size.x());
      plan_line(ArmId::kStacker, out, def_.pull_speed, "pull the block out", push_skip_);
      break;
    }
    case Phase::kLifting: {
      const ArmSnapshot& st = snap.arms[arm_index(ArmId::kStacker)];
      // up, higher than the hover: the carry starts with the tool and the
      // block clear of the levels above (they may have been dragged out a few mm)
      const Eigen::Isometry3d up = translated(st.X_WT, kUp_W * (def_.hover + def_.lift_extra));
      plan_line(ArmId::kStacker, up, def_.cartesian_speed, "lift the block", push_skip_);
      break;
    }
    case Phase::kCarrying: {
      // the slot is the block's from now on: a queued push goes to the next
      if (!result_.to) {
        target_ = rules_.next_placement();
        rules_.reserve(result_.block, target_);
        result_.to = target_;
      }
      const Eigen::Isometry3d X_slot = translated(rules_.slot_pose(target_), kUp_W * def_.place_drop);
      const ArmSnapshot& st = snap.arms[arm_index(ArmId::kStacker)];
      const BlockState b = world_.block(BlockId{result_.block});
      X_TB_ = st.X_WT.inverse() * b.X_WB;
      const std::vector<Capsule> carried = {carried_block_capsule(st.X_WF, b.X_WB, b.size)};
      // the block is symmetric end for end: place it either way round
      // (turned about its own centre), the one the tool turns least to first
      const Eigen::Isometry3d place = X_slot * X_TB_.inverse();
      const Eigen::Isometry3d flipped =
          X_slot * Eigen::Isometry3d(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ())) * X_TB_.inverse();
      std::vector<Eigen::Isometry3d> goals = {translated(place, kUp_W * def_.hover),
                                              translated(flipped, kUp_W * def_.hover)};
      if (pose_turn(st.X_WT, flipped) < pose_turn(st.X_WT, place)) std::swap(goals[0], goals[1]);
      if (plan_free(ArmId::kStacker, goals, "carry the block over the tower", {-kUp_W * def_.hover, kUp_W * def_.hover},
                    carried, {result_.block}))
        place_X_WT_ = translated(last_goal_, -kUp_W * def_.hover);
      break;
    }
    case Phase::kPlacing: {
      plan_line(ArmId::kStacker, place_X_WT_, def_.cartesian_speed, "lower the block into its slot", {result_.block});
      break;
    }
    case Phase::kReleasing:
      world_.set_suction(ArmId::kStacker, false);
      break;
    case Phase::kStackerRetreat: {
      const Eigen::Isometry3d up = translated(snap.arms[arm_index(ArmId::kStacker)].X_WT, kUp_W * def_.hover);
      // straight up from the top: nothing of the level placed into or the
      // one under it can be in the way
      plan_line(ArmId::kStacker, up, def_.cartesian_speed, "rise from the tower",
                blocks_in_levels(rules_, target_.level - 1, target_.level, result_.block));
      break;
    }
    case Phase::kSettling:
      // the stacker goes home while the tower settles, unless a queued push
      // is under way (it goes to that block straight from here)
      if (!stacker_wanted_) plan_home(ArmId::kStacker);
      break;
    case Phase::kRecovering: {
      if (world_.suction_on(ArmId::kStacker)) world_.set_suction(ArmId::kStacker, false);
      planner_.hold_all();
      // straight up: the cup works beside the tower, so nothing is above it;
      // the planner's blocks are left out (physics has them)
      std::set<uint32_t> all;
      for (const BlockState& b : world_.blocks()) all.insert(b.id.index);
      const Eigen::Isometry3d up = translated(world_.tool_pose(ArmId::kStacker), kUp_W * (def_.hover + def_.lift_extra));
      // (if even that cannot be planned, it goes home from where it is)
      recover_home_ = false;
      const auto error = planner_.plan_line(ArmId::kStacker, up, def_.cartesian_speed, "back off", all);
      if (error && error->code == kWaitForOtherArm) waiting_ = true;
      break;
    }
    case Phase::kIdle:
    case Phase::kDone:
      break;
  }
}

void Turn::after_step() {
  if (phase_ == Phase::kDone) return;
  ++steps_;
  // the referee watches the whole turn
  if (steps_ % static_cast<uint64_t>(def_.fall_check_every) == 0) {
    std::map<uint32_t, Eigen::Isometry3d> poses;
    for (const BlockState& b : world_.blocks()) poses[b.id.index] = b.X_WB;
    const FallReport fall = rules_.check_fall(poses);
    if (fall.fallen) {
      finish(Outcome::kFallen, std::string("the tower fell while ") + to_string(phase_) + ": " + fall.reason);
      return;
    }
  }
  if (waiting_) {
    // plan the phase again once the other arm has come to rest
    if (motion_done(other(phase_arm(phase_)))) {
      waiting_ = false;
      enter(phase_);
    }
    return;
  }
  const double t = world_.time() - phase_start_;
  switch (phase_) {
    case Phase::kPusherApproach:
      if (motion_done(ArmId::kPusher) && !push_held_) enter(Phase::kPushing);
      break;
    case Phase::kPushing:
    case Phase::kPushingOut: {
      const double raw = tool_force(ArmId::kPusher);
      filtered_force_ += (raw - filtered_force_) * std::min(1.0, world_.dt() / kForceTau);
      const double force = filtered_force_;
      result_.peak_push_force = std::max(result_.peak_push_force, force);
      const Eigen::Vector3d tip = world_.tool_pose(ArmId::kPusher).translation();
      const double travel = (tip - contact_W_).dot(push_dir_W_);  // > 0 once the stick is in contact
      result_.push_distance = (world_.block(BlockId{result_.block}).X_WB.translation() - block_start_W_).dot(push_dir_W_);
      if ((travel < def_.tight_window && force > tight_threshold_) || force > def_.abort_force) {
        pending_outcome_ = Outcome::kTight;
        enter(Phase::kPusherRetract);
      } else if (motion_done(ArmId::kPusher)) {
        // the probe is through the window: the block gave; then the rest
        enter(phase_ == Phase::kPushing ? Phase::kPushingOut : Phase::kPusherRetract);
      }
      break;
    }
    case Phase::kPusherRetract:
      // the pusher waits where it backed out to, clear of the tower: after a
      // tight block the player chooses again (the next approach starts from
      // here), otherwise the stacker takes over
      if (motion_done(ArmId::kPusher)) {
        if (pending_outcome_ == Outcome::kTight) {
          finish(Outcome::kTight, "block " + std::to_string(result_.block) + " is tight: it resisted with " +
                                      std::to_string(std::lround(result_.peak_push_force * 100) / 100.0).substr(0, 4) +
                                      " N early in the push; choose another");
        } else {
          enter(Phase::kStackerApproach);
        }
      }
      break;
    case Phase::kPusherClear:
      if (motion_done(ArmId::kPusher)) enter(Phase::kStackerApproach);
      break;
    case Phase::kStackerApproach:
      if (motion_done(ArmId::kStacker)) enter(Phase::kStackerDescend);
      break;
    case Phase::kStackerDescend:
      if (motion_done(ArmId::kStacker)) enter(Phase::kGripping);
      break;
    case Phase::kGripping: {
      const auto held = world_.held_block(ArmId::kStacker);
      if (held && held->index == result_.block) {
        enter(Phase::kPulling);
      } else if (held) {
        fail("grip_failed", "the cup gripped block " + std::to_string(held->index) + " instead");
      } else if (t > def_.grip_timeout && !grip_retried_) {
        // the end may sit a little lower than planned (the block tilts on a
        // light level): come down a few mm more, once
        grip_retried_ = true;
        phase_start_ = world_.time();
        Eigen::Isometry3d lower = world_.tool_pose(ArmId::kStacker);
        lower.translation() -= kUp_W * def_.grip_retry_drop;
        plan_line(ArmId::kStacker, lower, 0.25 * def_.cartesian_speed, "press the cup onto the block", push_skip_);
      } else if (t > def_.grip_timeout && motion_done(ArmId::kStacker)) {
        fail("grip_failed", "the cup did not grip the block");
      }
      break;
    }
    case Phase::kPulling:
    case Phase::kLifting:
    case Phase::kCarrying:
    case Phase::kPlacing: {
      if (!world_.held_block(ArmId::kStacker)) {
        fail("dropped", "the block dropped from the cup while " + std::string(to_string(phase_)));
        break;
      }
      if (motion_done(ArmId::kStacker)) enter(static_cast<Phase>(static_cast<int>(phase_) + 1));
      break;
    }
    case Phase::kReleasing:
      if (t > kReleaseWait) {
        rules_.place(result_.block, target_);
        enter(Phase::kStackerRetreat);
      }
      break;
    case Phase::kStackerRetreat:
      if (motion_done(ArmId::kStacker)) enter(Phase::kSettling);
      break;
    case Phase::kRecovering:
      if (!motion_done(ArmId::kStacker)) break;
      if (!recover_home_) {
        recover_home_ = true;
        if (!planner_.plan_home(ArmId::kStacker)) break;
      }
      result_.failure = recover_failure_;
      finish(Outcome::kFailed, recover_reason_);
      break;
    case Phase::kSettling:
      if (motion_done(ArmId::kStacker) && t > def_.settle_min &&
          (world_.awake_blocks() == 0 || t > def_.settle_max)) {
        std::map<uint32_t, Eigen::Isometry3d> poses;
        for (const BlockState& b : world_.blocks()) poses[b.id.index] = b.X_WB;
        const FallReport fall = rules_.check_fall(poses);
        if (fall.fallen)
          finish(Outcome::kFallen, "the tower fell: " + fall.reason);
        else
          finish(Outcome::kStanding, "block " + std::to_string(result_.block) + " is on top, level " +
                                         std::to_string(target_.level) + "; the tower stands");
      }
      break;
    case Phase::kIdle:
    case Phase::kDone:
      break;
  }
}

}  // namespace jenga::game
