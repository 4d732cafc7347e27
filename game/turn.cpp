#include "game/turn.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace jenga::game {

namespace {

constexpr double kReleaseWait = 0.2;      // s with the suction off before retreating
constexpr double kBackOutMore = 0.01;     // m past the pre-push pose the stick backs out after a failure
constexpr double kFreeBackOut = 0.05;     // m the stick backs out when a turn finds it in the tower
// a placed block further than this from where it was put down has slid (m, rad)
constexpr double kPlaceSlid = 0.003;
constexpr double kPlaceTurned = 0.06;
const Eigen::Vector3d kUp_W(0, 0, 1);

}  // namespace

const char* to_string(Phase p) {
  switch (p) {
    case Phase::kIdle: return "idle";
    case Phase::kPusherApproach: return "approaching";
    case Phase::kPushing: return "pushing";
    case Phase::kPushingOut: return "pushing out";
    case Phase::kPusherClear: return "clearing";
    case Phase::kPusherRetract: return "retracting";
    case Phase::kPusherRecovering: return "backing out";
    case Phase::kStackerApproach: return "approaching";
    case Phase::kStackerDescend: return "descending";
    case Phase::kGripping: return "gripping";
    case Phase::kPulling: return "pulling";
    case Phase::kLifting: return "lifting";
    case Phase::kCarrying: return "carrying";
    case Phase::kPlacing: return "placing";
    case Phase::kReleasing: return "releasing";
    case Phase::kStackerRetreat: return "returning";
    case Phase::kPuttingBack: return "putting back";
    case Phase::kRecovering: return "recovering";
    case Phase::kSettling: return "settling";
    case Phase::kDone: return "done";
  }
  return "unknown";
}

ArmId phase_arm(Phase p) {
  const bool pusher = p == Phase::kPusherApproach || p == Phase::kPushing || p == Phase::kPushingOut ||
                      p == Phase::kPusherRetract || p == Phase::kPusherClear || p == Phase::kPusherRecovering;
  return pusher ? ArmId::kPusher : ArmId::kStacker;
}

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kStanding: return "standing";
    case Outcome::kTight: return "tight";
    case Outcome::kRisky: return "risky";
    case Outcome::kFallen: return "fallen";
    case Outcome::kFailed: return "failed";
  }
  return "unknown";
}

Turn::Opening Turn::open(const World& world, const TowerRules& rules, const TurnDef& def, uint32_t block) {
  Opening o;
  const auto from = rules.slot_of(block);
  if (!from) throw std::invalid_argument("turn: block " + std::to_string(block) + " is not in the tower");
  o.from = *from;
  // the books once the block is taken (the rules themselves are taken from
  // only when the turn goes ahead)
  const TowerRules taken = rules.without(block);
  // push along the block's long axis, away from the pusher (toward the stacker)
  o.block = world.block(BlockId{block});
  o.line = tower_push_line(world, def, o.block);
  // the stick slides between the levels above and below, and the cup works
  // right beside them: their blocks are not obstacles for the straight push,
  // retreat, descent and pull (physics has them)
  o.skip = blocks_in_levels(taken, o.from.level - 1, o.from.level + 1, block);
  o.tight_threshold = tight_threshold(def, taken.top_level(), o.from.level);
  return o;
}

Turn::Turn(const TurnContext& context, const TurnStart& start)
    : world_(context.world),
      rules_(context.rules),
      def_(context.def),
      planner_(context.world, context.pusher_spheres, context.stacker_spheres, context.def, start.seed,
               context.schedule),
      runner_(Phase::kIdle, &result_.phases),
      opening_(open(context.world, context.rules, context.def, start.block)),
      push_(world_, planner_, def_, start.block, opening_.line, opening_.skip, opening_.tight_threshold),
      take_(world_, planner_, rules_, def_, start.block, opening_.line.dir_W, opening_.skip),
      place_(world_, planner_, rules_, def_, start.block) {
  if (start.queued) planner_.set_owns(ArmId::kStacker, false);
  const uint32_t block = start.block;
  result_.block = block;
  result_.start_time = world_.time();
  result_.from = opening_.from;
  // pushed out for the cup, would its centre pass the edge of what holds it
  // up? It would tip before the cup is on it
  if (const auto reach = def_.refuse_tipping ? support_reach(world_, rules_, block, opening_.line.dir_W) : std::nullopt;
      reach && opening_.line.depth + def_.push_slide > *reach) {
    refusal_ = "block " + std::to_string(block) + " would tip once pushed out: level " +
               std::to_string(opening_.from.level - 1) + " holds it up only " +
               std::to_string(std::lround(std::max(*reach, 0.0) * 1000)) +
               " mm along the push from its centre, and the push for the cup moves it " +
               std::to_string(std::lround((opening_.line.depth + def_.push_slide) * 1000)) + " mm: choose another";
    runner_.end(Phase::kDone);
    return;
  }
  // plan the whole turn before touching the tower: once pushed out, can the
  // stacker take the block (grip, pull, lift) and place it? Otherwise the
  // block would be left sticking out (for a queued push: into the slot
  // after the one the block before is carried to)
  if (!can_take_pushed(planner_, world_, rules_.without(block), def_, block, opening_.block, opening_.line.dir_W,
                       opening_.line.depth, opening_.skip)) {
    // nothing has moved, the books are as they were, and no arm is commanded
    refusal_ = "the stacker could not take block " + std::to_string(block) +
               " once pushed out (no pose over its end from which it can pull, lift and then place it): "
               "choose another";
    runner_.end(Phase::kDone);
    return;
  }
  // and can its way there be planned? (a turn of its own: the stacker is
  // where it will start from; a queued push's stacker is still busy)
  if (!start.queued) {
    if (const auto why = can_approach_pushed(planner_, world_, rules_.without(block), def_, block, opening_.block,
                                             opening_.line.dir_W, opening_.line.depth, opening_.skip)) {
      refusal_ = "the stacker could not take block " + std::to_string(block) + " once pushed out (" + why->message +
                 "): choose another";
      runner_.end(Phase::kDone);
      return;
    }
  }
  rules_.take(block);
  since_start_.arm(world_, {block});
  if (!start.queued && planner_.start_blocked(ArmId::kPusher)) {
    // the stick was left among the blocks (or against the stacker): it
    // backs out along its axis and goes home before the approach
    freeing_ = true;
    enter(Phase::kPusherRecovering);
    return;
  }
  enter(Phase::kPusherApproach);
  // the pusher could not plan its way to the block: nothing has moved (the
  // books went back as they were), so it is a refusal, not a failed turn
  if (done()) refusal_ = "block " + std::to_string(block) + ": " + result_.reason + "; choose another";
}

bool Turn::takes_queued_push() const {
  const Phase p = phase();
  const bool carrying =
      p >= Phase::kCarrying && p <= Phase::kSettling && p != Phase::kRecovering && !backed_off_;
  return carrying && owns(ArmId::kPusher) && motion_done(ArmId::kPusher);
}

void Turn::abort(const std::string& reason) {
  if (done()) return;
  result_.failure = "game_over";
  finish(Outcome::kFailed, reason);
}

ArmActivity Turn::activity(ArmId arm) const {
  ArmActivity a;
  const Phase p = phase();
  const bool pusher_phase = phase_arm(p) == ArmId::kPusher;
  const bool settling = p == Phase::kSettling;
  if (settling) {
    a.phase = "settling";
  } else if ((arm == ArmId::kPusher) == pusher_phase && p != Phase::kDone && p != Phase::kIdle) {
    a.phase = runner_.waiting() ? "waiting" : to_string(p);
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
  const Phase p = phase();
  const bool at_tower = (p >= Phase::kStackerDescend && p <= Phase::kStackerRetreat) || p == Phase::kPuttingBack;
  if (at_tower) {
    recover_failure_ = failure;
    recover_reason_ = reason;
    enter(Phase::kRecovering);
    return;
  }
  // the same for the stick in the tower: it backs out along the push, then home
  const bool stick_in = p == Phase::kPushing || p == Phase::kPushingOut || p == Phase::kPusherRetract;
  if (stick_in) {
    recover_failure_ = failure;
    recover_reason_ = reason;
    enter(Phase::kPusherRecovering);
    return;
  }
  result_.failure = failure;
  finish(Outcome::kFailed, reason);
}

std::optional<Turn::Verdict> Turn::decided() const {
  if (backed_off_) return backed_off_;
  if (phase() != Phase::kPusherRetract) return std::nullopt;
  if (push_.risky())
    return Verdict{Outcome::kRisky,
                   disturbed(*push_.risk(), "pushed") + ": the pusher backed off before the tower fell; choose another"};
  if (push_.tight())
    return Verdict{Outcome::kTight, "block " + std::to_string(result_.block) + " is tight: it resisted with " +
                                        std::to_string(std::lround(result_.peak_push_force * 100) / 100.0).substr(0, 4) +
                                        " N early in the push; choose another"};
  return std::nullopt;
}

void Turn::finish(Outcome outcome, const std::string& reason) {
  result_.outcome = outcome;
  result_.reason = reason;
  result_.end_time = world_.time();
  // the block goes back to its place in the books, unless it was placed or
  // had already left the tower (pulled out): then it is out of the game
  if (rules_.in_play(result_.block)) {
    if (take_.pulled()) rules_.discard(result_.block);
    else rules_.place(result_.block, result_.from);
  }
  if (owns(ArmId::kStacker) && world_.suction_on(ArmId::kStacker)) world_.set_suction(ArmId::kStacker, false);
  planner_.hold_all();  // the arms hold where they are
  runner_.end(Phase::kDone);
}

void Turn::end_backed_off(const Verdict& v) {
  // the tower settles and the referee looks before the turn ends with the
  // verdict (sessions from before settle_after_backoff ended it at once)
  if (def_.settle_after_backoff) {
    backed_off_ = v;
    enter(Phase::kSettling);
  } else {
    finish(v.outcome, v.reason);
  }
}

bool Turn::check(const std::optional<SkillError>& error) {
  if (!error) return true;
  if (error->code == kWaitForOtherArm) runner_.wait();
  else fail(error->code, error->message);
  return false;
}

void Turn::enter(Phase p) {
  // (a phase planned again after a wait for the other arm is still the same phase)
  runner_.begin(p, world_.time());
  switch (p) {
    case Phase::kPusherApproach:
      check(push_.approach());
      break;
    case Phase::kPushing:
      // first the probe: slowly through the window in which "tight" is
      // judged; then, if the block gives, the rest of the push faster
      check(push_.probe());
      break;
    case Phase::kPushingOut:
      check(push_.push_out());
      break;
    case Phase::kPusherRetract:
      if (const auto error = push_.back_off()) {
        // a push found tight or risky whose straight back-off cannot be
        // planned (its start against a block the push moved) backs out as
        // after a failure, the blocks left out of the check (physics has
        // them), and ends with its verdict once the pusher is home
        if (error->code != kWaitForOtherArm && def_.backoff_recovers && (push_.tight() || push_.risky())) {
          const Verdict v = *decided();
          backoff_verdict_ = Verdict{v.outcome, v.reason + " (the pusher backed out with the blocks left out of the check: " +
                                                    error->message + ")"};
          enter(Phase::kPusherRecovering);
        } else {
          check(error);
        }
        break;
      }
      if (push_.tight() || push_.risky() || !owns(ArmId::kStacker)) break;
      // the stacker sets off while the pusher backs out, unless their timed
      // motions would meet (the planner checks them against each other); if
      // it cannot now, it sets off once the pusher is out of the way
      (void)take_.approach();
      break;
    case Phase::kStackerApproach: {
      // first with the pusher where it backed out to; if the stacker cannot
      // take the block so, the pusher goes home and the stacker tries again
      if (take_.started()) break;
      const auto error = take_.approach();
      if (error && error->code != kWaitForOtherArm && !push_.cleared()) {
        enter(Phase::kPusherClear);
      } else if (const auto astray = error && error->code != kWaitForOtherArm && def_.astray_is_risky
                                         ? pushed_astray(opening_.block.X_WB, world_.block(BlockId{result_.block}).X_WB,
                                                         opening_.line.dir_W, opening_.line.depth, def_.push_slide)
                                         : std::nullopt) {
        // the pusher is home, the stacker has not moved, the block lies where
        // the push left it: the tower settles (as after a back-off) and the
        // turn ends risky
        const Verdict v{Outcome::kRisky, "block " + std::to_string(result_.block) + " lies astray: the push " + *astray +
                                             ", and the stacker cannot take it there (" + error->message +
                                             "); choose another"};
        astray_ = true;
        end_backed_off(v);
      } else {
        check(error);
      }
      break;
    }
    case Phase::kPusherClear:
      check(push_.clear());
      break;
    case Phase::kStackerDescend:
      check(take_.descend());
      break;
    case Phase::kGripping:
      take_.grip();
      break;
    case Phase::kPulling:
      check(take_.pull());
      break;
    case Phase::kLifting:
      check(take_.lift());
      break;
    case Phase::kCarrying: {
      const auto error = place_.carry();
      result_.to = place_.target();
      check(error);
      break;
    }
    case Phase::kPlacing:
      check(place_.lower());
      break;
    case Phase::kReleasing:
      place_.release();
      break;
    case Phase::kStackerRetreat:
      check(place_.rise());
      break;
    case Phase::kSettling:
      // the stacker goes home while the tower settles, unless a queued push
      // is under way (it goes to that block straight from here)
      if (!stacker_wanted_ && !backed_off_) check(planner_.plan_home(ArmId::kStacker));
      break;
    case Phase::kPuttingBack:
      if (const auto error = take_.put_back(); error && error->code != kWaitForOtherArm) {
        // it cannot go back: let go where it is, rise and go home. The tower
        // still stands, and the block is as the pull left it: risky
        recover_outcome_ = Outcome::kRisky;
        recover_reason_ = pull_disturbed_ + ": the stacker could not put it back (" + error->message +
                          ") and let go where it was before the tower fell; choose another";
        enter(Phase::kRecovering);
      } else {
        check(error);
      }
      break;
    case Phase::kRecovering:
      recover();
      break;
    case Phase::kPusherRecovering:
      recover_pusher();
      break;
    case Phase::kIdle:
    case Phase::kDone:
      break;
  }
}

bool Turn::recovered_home(ArmId arm) {
  if (!motion_done(arm)) return false;
  if (recovery_ == Recovery::kRising) {
    recovery_ = Recovery::kGoingHome;
    // the turn ends once home (if even home cannot be planned, where it is)
    if (!planner_.plan_home(arm)) return false;
  }
  return true;
}

std::set<uint32_t> Turn::all_blocks() const {
  std::set<uint32_t> all;
  for (const BlockState& b : world_.blocks()) all.insert(b.id.index);
  return all;
}

void Turn::recover_pusher() {
  planner_.hold_all();
  // back along the push axis, out of the tower: the stick is in contact with
  // its block and slides between the levels next to it, so the blocks are
  // left out of the check (physics has them)
  // (along the stick's own axis: after a failure it lies on the push line;
  // left in the tower by an earlier turn, on that turn's)
  const Eigen::Isometry3d X_WT = world_.tool_pose(ArmId::kPusher);
  const Eigen::Vector3d axis = X_WT.linear().col(2);
  const double in = freeing_ ? kFreeBackOut
                             : (X_WT.translation() - opening_.line.contact_W).dot(axis) + def_.approach_clearance +
                                   kBackOutMore;
  const Eigen::Isometry3d out = translated(X_WT, -axis * std::max(in, kBackOutMore));
  recovery_ = Recovery::kRising;
  const auto error = planner_.plan_line(ArmId::kPusher, out, def_.cartesian_speed, "back out of the tower", all_blocks());
  if (error && error->code == kWaitForOtherArm) runner_.wait();
}

void Turn::recover() {
  if (world_.suction_on(ArmId::kStacker)) world_.set_suction(ArmId::kStacker, false);
  planner_.hold_all();
  // straight up: the cup works beside the tower, so nothing is above it;
  // the planner's blocks are left out (physics has them)
  const Eigen::Isometry3d up = translated(world_.tool_pose(ArmId::kStacker), kUp_W * (def_.hover + def_.lift_extra));
  // (if even that cannot be planned, it goes home from where it is)
  recovery_ = Recovery::kRising;
  const auto error = planner_.plan_line(ArmId::kStacker, up, def_.cartesian_speed, "back off", all_blocks());
  if (error && error->code == kWaitForOtherArm) runner_.wait();
}

std::string Turn::disturbed(const Disturbance& d, const std::string& verb) const {
  const auto slot = rules_.slot_of(d.block);
  std::string which = "block " + std::to_string(d.block);
  if (slot) which += " of level " + std::to_string(slot->level);
  return which + " moved " + std::to_string(std::lround(d.moved * 1000)) + " mm and tilted " +
         std::to_string(std::lround(d.tilt * 180 / std::numbers::pi)) + " deg while block " +
         std::to_string(result_.block) + " was " + verb;
}

void Turn::log_touches() {
  const Phase p = phase();
  const auto held = world_.held_block(ArmId::kStacker);
  for (const Touch& t : world_.touches()) {
    if (t.other != TouchKind::kArmLink && t.other != TouchKind::kTool) continue;
    const ArmId arm = t.arm == 0 ? ArmId::kPusher : ArmId::kStacker;
    const int link = t.other == TouchKind::kTool ? 7 : t.link;
    // the tool on the block in play is what the phases are for (the stick's
    // tip on its end face, the cup on its top face); the cup on the block it holds
    const bool own_block = t.block.index == result_.block;
    if (t.other == TouchKind::kTool && (own_block || (held && held->index == t.block.index))) continue;
    const bool logged = std::any_of(result_.touches.begin(), result_.touches.end(), [&](const ArmTouch& a) {
      return a.phase == p && a.arm == arm && a.link == link && a.block == t.block.index;
    });
    if (!logged) result_.touches.push_back({p, arm, link, t.block.index, world_.time()});
  }
}

void Turn::log_watch() {
  const Phase p = phase();
  if (result_.watch.empty() || result_.watch.back().phase != p) result_.watch.push_back({p, {}});
  Disturbance& w = result_.watch.back().worst;
  const Disturbance now = since_start_.worst(world_);
  if (now.moved > w.moved) w = now;
}

void Turn::after_step() {
  if (done()) return;
  ++steps_;
  log_touches();
  log_watch();
  // the referee watches the whole turn
  if (steps_ % static_cast<uint64_t>(def_.fall_check_every) == 0) {
    std::map<uint32_t, Eigen::Isometry3d> poses;
    for (const BlockState& b : world_.blocks()) poses[b.id.index] = b.X_WB;
    const FallReport fall = rules_.check_fall(poses);
    if (fall.fallen) {
      finish(Outcome::kFallen, std::string("the tower fell while ") + to_string(phase()) + ": " + fall.reason);
      return;
    }
  }
  if (runner_.waiting()) {
    // plan the phase again once the other arm has come to rest
    if (runner_.wait_over(motion_done(other(phase_arm(phase()))))) enter(phase());
    return;
  }
  const Phase p = phase();
  const double t = world_.time() - runner_.start();
  switch (p) {
    case Phase::kPusherApproach:
      if (motion_done(ArmId::kPusher) && !push_held_) enter(Phase::kPushing);
      break;
    case Phase::kPushing:
    case Phase::kPushingOut: {
      const PushVerdict verdict = push_.watch(p == Phase::kPushing);
      result_.peak_push_force = push_.peak_force();
      result_.push_distance = push_.distance();
      if (verdict == PushVerdict::kTight || verdict == PushVerdict::kRisky || verdict == PushVerdict::kDone)
        enter(Phase::kPusherRetract);
      else if (verdict == PushVerdict::kGave) enter(Phase::kPushingOut);
      break;
    }
    case Phase::kPusherRetract:
      // the pusher waits where it backed out to, clear of the tower: after a
      // tight block the player chooses again (the next approach starts from
      // here), otherwise the stacker takes over
      if (motion_done(ArmId::kPusher)) {
        const auto v = decided();
        if (!v) {
          enter(Phase::kStackerApproach);
        } else {
          end_backed_off(*v);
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
      uint32_t held = 0;
      switch (take_.watch_grip(t, &held)) {
        case GripVerdict::kHeld:
          enter(Phase::kPulling);
          break;
        case GripVerdict::kOther:
          fail("grip_failed", "the cup gripped block " + std::to_string(held) + " instead");
          break;
        case GripVerdict::kPress:
          runner_.restart(world_.time());
          check(take_.press());
          break;
        case GripVerdict::kMissed:
          fail("grip_failed", "the cup did not grip the block");
          break;
        case GripVerdict::kWaiting:
          break;
      }
      break;
    }
    case Phase::kPuttingBack:
      // the block is back where the pull began: let go, rise, go home; the turn ends risky
      if (motion_done(ArmId::kStacker)) {
        recover_outcome_ = Outcome::kRisky;
        enter(Phase::kRecovering);
      }
      break;
    case Phase::kPulling:
    case Phase::kLifting:
    case Phase::kCarrying:
    case Phase::kPlacing: {
      if (p == Phase::kPulling) {
        // a careful player stops pulling when the block above comes along
        if (const auto d = take_.pull_disturbed()) {
          planner_.hold_all();
          pull_disturbed_ = disturbed(*d, "pulled");
          recover_reason_ = pull_disturbed_ + ": the stacker put it back and let go before the tower fell; choose another";
          enter(Phase::kPuttingBack);
          break;
        }
      }
      if (!world_.held_block(ArmId::kStacker)) {
        fail("dropped", "the block dropped from the cup while " + std::string(to_string(p)));
        break;
      }
      if (!motion_done(ArmId::kStacker)) break;
      // the last few mm of the placement slowly
      if (p == Phase::kPlacing && place_.lowers_slowly()) check(place_.lower_slowly());
      else enter(static_cast<Phase>(static_cast<int>(p) + 1));
      break;
    }
    case Phase::kReleasing:
      if (t > kReleaseWait) {
        place_.land();
        enter(Phase::kStackerRetreat);
      }
      break;
    case Phase::kStackerRetreat:
      if (motion_done(ArmId::kStacker)) enter(Phase::kSettling);
      break;
    case Phase::kRecovering:
      if (!recovered_home(ArmId::kStacker)) break;
      result_.failure = recover_failure_;
      finish(recover_outcome_, recover_reason_);
      break;
    case Phase::kPusherRecovering:
      if (!recovered_home(ArmId::kPusher)) break;
      if (freeing_) {
        // free and home: now the turn's own approach
        freeing_ = false;
        enter(Phase::kPusherApproach);
        break;
      }
      if (backoff_verdict_) {
        end_backed_off(*backoff_verdict_);  // home after backing out of a tight or risky push
        break;
      }
      result_.failure = recover_failure_;
      finish(Outcome::kFailed, recover_reason_);
      break;
    case Phase::kSettling:
      if (motion_done(backed_off_ ? ArmId::kPusher : ArmId::kStacker) && t > def_.settle_min &&
          (world_.awake_blocks() == 0 || t > def_.settle_max)) {
        std::map<uint32_t, Eigen::Isometry3d> poses;
        for (const BlockState& b : world_.blocks()) poses[b.id.index] = b.X_WB;
        // a block left astray goes back into the books where it came from:
        // the referee looks at it too (it may have tipped or be out too far)
        std::optional<TowerRules> with_block;
        if (astray_) {
          with_block = rules_;
          with_block->place(result_.block, result_.from);
        }
        const FallReport fall = (with_block ? *with_block : rules_).check_fall(poses);
        if (fall.fallen) {
          finish(Outcome::kFallen, (backed_off_ ? "the tower fell after the pusher backed off: " : "the tower fell: ") +
                                       fall.reason);
          break;
        }
        if (backed_off_) {
          finish(backed_off_->outcome, backed_off_->reason);
          break;
        }
        // the placement verified: does the block lie where it was put down?
        const PlacementError e = placement_error(place_.put_down(), world_.block(BlockId{result_.block}).X_WB);
        result_.placed = e;
        std::string how = "block " + std::to_string(result_.block) + " is on top, level " +
                          std::to_string(place_.target()->level) + "; the tower stands";
        if (e.lateral > kPlaceSlid || std::abs(e.vertical) > kPlaceSlid || e.yaw > kPlaceTurned)
          how += " (but the block slid " + std::to_string(std::lround(e.lateral * 1000)) + " mm and turned " +
                 std::to_string(std::lround(e.yaw * 180 / std::numbers::pi)) + " deg from where it was put down)";
        finish(Outcome::kStanding, how);
      }
      break;
    case Phase::kIdle:
    case Phase::kDone:
      break;
  }
}

}  // namespace jenga::game
