// What every skill of the arms shares (the push, the pick and place of a
// turn, and the build's pick from the table): free moves planned with the
// closed-form IK and RRT-Connect, straight tool lines, the way home, and the
// trajectories that feed the joint servos step by step. Planning is
// deterministic: every plan draws its seed from the skill's seed and a plan
// counter, and budgets count iterations.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/physics/world.h"
#include "game/turn_def.h"
#include "planners/arm_checker.h"
#include "planners/arm_spheres.h"
#include "planners/motion_validator.h"
#include "planners/planner.h"
#include "planners/trajectory.h"

namespace jenga::game {

// why a plan failed: a machine-readable code ("no_ik", "no_path", ...) and words
struct SkillError {
  std::string code;
  std::string message;
};

// a tool frame with z along `z_W` and x as near `x_hint_W` as possible, turned by `roll` about z
Eigen::Isometry3d tool_frame(const Eigen::Vector3d& p_W, const Eigen::Vector3d& z_W, const Eigen::Vector3d& x_hint_W,
                             double roll);
Eigen::Isometry3d translated(Eigen::Isometry3d X, const Eigen::Vector3d& d_W);
// X_WT turned about its own z by `rolls` equally spaced angles
std::vector<Eigen::Isometry3d> rolled(const Eigen::Isometry3d& X_WT, int rolls);
// the angle between two tool orientations
double pose_turn(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);
ArmId other(ArmId a);

// the arms' committed motions, shared by every skill that commands them: a
// turn and the queued push of the next one. Each arm's motion belongs to one
// skill at a time; every new motion is checked against the other arm's timed
// one (planners/two_arm.h), so that two skills moving the arms at once never
// let them meet
struct ArmSchedule {
  struct Motion {
    planners::Trajectory trajectory;
    double t0 = 0.0;
    bool active = false;  // after its end the arm rests at the last point
    // the arm as planned, with what it carries (nullptr: the bare arm)
    std::shared_ptr<const planners::ArmSpheres> spheres;
  };
  Motion motion[kNumArms];
};

// room at the joint limits (TurnDef::limit_room). A goal with a joint within
// kLimitRoom of a limit is taken 2 pi round where that has the room: a line
// from there, such as the rise after a release, would run into the limit
constexpr double kLimitRoom = 0.05;  // rad
JointVector off_limits(const ArmModel& model, JointVector q);
// a joint at most kLimitOvershoot past a limit (a goal at the limit, the
// servo's overshoot) is planned from the limit: the first sample is that close
constexpr double kLimitOvershoot = 0.005;  // rad
JointVector back_to_limits(const ArmModel& model, JointVector q);

// the follow-up lines of a move that grips a block on the way: from line
// `from_line` on, the block (lying at X_WB) hangs from the tool. The lines
// are checked as usual (the block slides along its level, physics has it);
// the configuration they end in, where the carry starts, is checked with the
// block attached (and itself no obstacle)
struct FollowUpGrip {
  size_t from_line = 0;
  uint32_t block = 0;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

// a free move for SkillPlanner::plan_free: where to, what for, and what the
// arm must manage on the way and after it. The defaults ask for the plainest
// move: no lines after it, nothing carried, every block an obstacle
struct FreeMoveRequest {
  std::vector<Eigen::Isometry3d> goals;  // tool poses in the world, any of which will do
  std::string what;                      // in words, for the error: "reach the block's end face"
  // the straight lines that follow the move: tool displacements in the world, in order
  std::vector<Eigen::Vector3d> follow_up;
  std::vector<Capsule> attached;  // what the arm carries (a held block), in the flange frame
  std::set<uint32_t> skip;        // blocks that are no obstacles for the free move
  std::set<uint32_t> line_skip;   // blocks that are no obstacles for the follow-up lines
  std::vector<int> tiers;         // per goal, lower tried first (empty: one tier)
  std::optional<FollowUpGrip> grip;  // a block gripped during the follow-up lines
};

// a plan that had to wait: the other arm's motion is in the way (or, while it
// moves, the plan failed against where it stands now). Plan again once it rests
inline constexpr const char* kWaitForOtherArm = "wait";

class SkillPlanner {
 public:
  using Motion = ArmSchedule::Motion;

  // `schedule`: shared with another skill (nullptr: this planner's own).
  // The planner commands the arms it owns (by default both)
  SkillPlanner(World& world, const planners::ArmSpheres& pusher_spheres, const planners::ArmSpheres& stacker_spheres,
               const TurnDef& def, uint64_t seed, ArmSchedule* schedule = nullptr);

  bool owns(ArmId arm) const { return owns_[arm_index(arm)]; }
  // hands an arm to or from another skill sharing the schedule
  void set_owns(ArmId arm, bool owns) { owns_[arm_index(arm)] = owns; }

  // feeds every active motion of the arms it owns to their servos for the coming step
  void before_step();
  // starts the motion unless it would meet the other arm's (then false)
  bool start_motion(ArmId arm, planners::Trajectory trajectory,
                    std::shared_ptr<const planners::ArmSpheres> spheres = nullptr);
  // the motion has ended (and the arm had kMotionSettle to come to rest)
  bool motion_done(ArmId arm) const;
  Motion& motion(ArmId arm) { return schedule_->motion[arm_index(arm)]; }
  const Motion& motion(ArmId arm) const { return schedule_->motion[arm_index(arm)]; }
  // every motion of the arms it owns stops; they hold their last reference
  void hold_all();

  // the blocks the planner sees as obstacles: by default where physics has
  // them; a skill that must not use ground truth gives its own view
  // (e.g. blocks found by the camera)
  void set_block_view(std::optional<std::vector<BlockState>> view) { block_view_ = std::move(view); }

  // a free move to one of `move.goals` (the one reached is returned in *reached).
  // Every closed-form IK solution of every goal is a candidate; candidates
  // are tried by tier (`move.tiers[i]` of goal i, lower first; none given: one
  // tier), then by the time a straight joint move there would take at the
  // joint speed limits, so that of equivalent goals (e.g. the rolls of a
  // round tool) the quickest to reach is tried first (within a tier each
  // candidate first gets a tenth of the RRT budget, the whole budget only
  // when none of the tier got through). A candidate must also carry the straight
  // lines that follow the move (`move.follow_up`, checked against every block
  // but `move.line_skip`), so the arm never arrives in a configuration from
  // which the next lines would cross a singularity. Every plan (free, home,
  // line) that would meet the other arm's motion, or fails while the other
  // arm moves, answers with the code kWaitForOtherArm: nothing was started;
  // plan again once the other arm rests.
  std::optional<SkillError> plan_free(ArmId arm, const FreeMoveRequest& move, Eigen::Isometry3d* reached = nullptr);
  // would plan_free find the move now, with the other arm at `other_q`
  // (e.g. its home: where it will be by then)? The same search, with seeds
  // of its own; nothing is started and no later plan changes
  std::optional<SkillError> can_plan_free(ArmId arm, const FreeMoveRequest& move, const JointVector& other_q) const;
  // does `goal` have a non-singular IK solution from which the `follow_up`
  // lines are feasible? (no free move is planned). Without `other_arm` the
  // other arm is left out (it will have moved by then)
  bool reachable(ArmId arm, const Eigen::Isometry3d& goal, const std::vector<Eigen::Vector3d>& follow_up,
                 const std::set<uint32_t>& line_skip, bool other_arm = true,
                 const std::optional<FollowUpGrip>& grip = std::nullopt) const;
  std::optional<SkillError> plan_home(ArmId arm, const std::vector<Capsule>& attached = {});
  // a straight tool line, checked against every obstacle but the blocks in
  // `skip` (the block the tool touches on purpose), with `attached` capsules
  std::optional<SkillError> plan_line(ArmId arm, const Eigen::Isometry3d& X_WT, double speed, const std::string& what,
                                      const std::set<uint32_t>& skip, const std::vector<Capsule>& attached = {});

  // the arm stands in collision with a block or the other arm now (e.g. a
  // stick left in the tower): every plan from here would fail to start
  bool start_blocked(ArmId arm) const;
  // where plans of `arm` start: its joints now, with TurnDef::limit_room
  // back_to_limits
  JointVector start_q(ArmId arm) const;
  // an IK solution of a goal unwrapped nearest `q0`, with TurnDef::limit_room
  // off_limits
  JointVector goal_q(const JointVector& ik_q, const JointVector& q0) const;

  const planners::ArmSpheres& spheres_of(ArmId arm) const;
  World& world() { return world_; }

 private:
  // a collision model for a straight line: this arm (with `attached`), every
  // block but `skip`, the other arm where it stands
  struct LineChecker {
    // `inflation`: the checker's (by default a straight line's margin / 2)
    LineChecker(const SkillPlanner& p, ArmId arm, const std::set<uint32_t>& skip,
                const std::vector<Capsule>& attached, bool other_arm = true, double inflation = -1.0);
    planners::ArmSpheres spheres;
    planners::CollisionWorld scene;
    planners::ArmChecker checker;
    planners::SphereMotionValidator motion;
  };
  bool lines_feasible(ArmId arm, JointVector q, Eigen::Isometry3d X_WT, const std::vector<Eigen::Vector3d>& follow_up,
                      const std::set<uint32_t>& skip, bool other_arm = true,
                      const std::optional<FollowUpGrip>& grip = std::nullopt) const;
  std::vector<planners::ObstacleBox> obstacles(const std::set<uint32_t>& skip) const;
  planners::ObstacleArm other_arm_obstacle(ArmId arm) const;
  // the other arm is under way (its motion has not ended)
  bool other_moving(ArmId arm) const { return !motion_done(other(arm)); }
  // a failed plan while the other arm moves is a wait (it may be in the way only for now)
  SkillError failure_or_wait(ArmId arm, SkillError error) const;
  // the kWaitForOtherArm error: "<arm> waits for the <other arm> <why>"
  static SkillError wait_error(ArmId arm, const std::string& why);
  // the candidate search of plan_free: `next_seed` gives each plan its seed,
  // `accept` takes a plan found (false: try the next candidate, as when it
  // would meet the other arm)
  struct SearchHooks {
    std::function<uint64_t()> next_seed;
    std::function<bool(const planners::PlanResult&, size_t goal)> accept;
  };
  std::optional<SkillError> search_free(ArmId arm, const FreeMoveRequest& move, planners::PlanRequest req,
                                        const SearchHooks& hooks) const;
  planners::PlanRequest free_move_request(ArmId arm, const std::vector<Capsule>& attached,
                                          const std::set<uint32_t>& skip) const;

  World& world_;
  const planners::ArmSpheres& pusher_spheres_;
  const planners::ArmSpheres& stacker_spheres_;
  TurnDef def_;
  uint64_t seed_;
  int plans_ = 0;  // counts plans so each gets its own seed
  ArmSchedule own_schedule_;
  ArmSchedule* schedule_;
  std::array<bool, kNumArms> owns_ = {true, true};
  std::optional<std::vector<BlockState>> block_view_;
};

}  // namespace jenga::game
