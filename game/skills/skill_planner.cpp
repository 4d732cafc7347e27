#include "game/skills/skill_planner.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "game/planning_scene.h"
#include "planners/cartesian.h"
#include "planners/two_arm.h"
#include "robots/ik.h"
#include "robots/kinematics.h"

namespace jenga::game {

namespace {

constexpr double kMotionSettle = 0.15;  // s after a trajectory's end before the next phase
// straight lines are checked like free moves, with a finer margin: they pass
// a few mm from the blocks beside the one in play
constexpr double kLineMargin = 0.001;
// m the arm may stand off its plan when a free move starts (TurnDef::carry_start_checked)
constexpr double kServoSlack = 0.0005;

}  // namespace

Eigen::Isometry3d tool_frame(const Eigen::Vector3d& p_W, const Eigen::Vector3d& z_W, const Eigen::Vector3d& x_hint_W,
                             double roll) {
  const Eigen::Vector3d z = z_W.normalized();
  Eigen::Vector3d x = (x_hint_W - x_hint_W.dot(z) * z).normalized();
  Eigen::Vector3d y = z.cross(x);
  const Eigen::Vector3d xr = std::cos(roll) * x + std::sin(roll) * y;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = xr;
  X.linear().col(1) = z.cross(xr);
  X.linear().col(2) = z;
  X.translation() = p_W;
  return X;
}

Eigen::Isometry3d translated(Eigen::Isometry3d X, const Eigen::Vector3d& d_W) {
  X.translation() += d_W;
  return X;
}

std::vector<Eigen::Isometry3d> rolled(const Eigen::Isometry3d& X_WT, int rolls) {
  std::vector<Eigen::Isometry3d> out;
  for (int k = 0; k < rolls; ++k) {
    Eigen::Isometry3d goal = X_WT;
    goal.linear() = X_WT.linear() *
                    Eigen::AngleAxisd(2.0 * std::numbers::pi * k / rolls, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out.push_back(goal);
  }
  return out;
}

double pose_turn(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

ArmId other(ArmId a) { return a == ArmId::kPusher ? ArmId::kStacker : ArmId::kPusher; }

SkillPlanner::SkillPlanner(World& world, const planners::ArmSpheres& pusher_spheres,
                           const planners::ArmSpheres& stacker_spheres, const TurnDef& def, uint64_t seed,
                           ArmSchedule* schedule)
    : world_(world),
      pusher_spheres_(pusher_spheres),
      stacker_spheres_(stacker_spheres),
      def_(def),
      seed_(seed),
      schedule_(schedule ? schedule : &own_schedule_) {}

void SkillPlanner::before_step() {
  for (ArmId arm : {ArmId::kPusher, ArmId::kStacker}) {
    const Motion& m = motion(arm);
    if (!owns(arm) || !m.active) continue;
    const planners::TrajectorySample s = m.trajectory.sample(world_.time() + world_.dt() - m.t0);
    world_.command_arm(arm, s.q, s.qd);
  }
}

bool SkillPlanner::start_motion(ArmId arm, planners::Trajectory trajectory,
                                std::shared_ptr<const planners::ArmSpheres> spheres) {
  if (!owns(arm)) throw std::logic_error(std::string("start_motion: the skill does not own the ") + to_string(arm));
  const Motion& o = motion(other(arm));
  // (an arm whose motion has ended rests where it stands: the plan was checked against that)
  if (o.active && world_.time() < o.t0 + o.trajectory.duration()) {
    const planners::TimedArm mine{spheres ? spheres.get() : &spheres_of(arm), world_.base_pose(arm), &trajectory,
                                  world_.time()};
    const planners::TimedArm theirs{o.spheres ? o.spheres.get() : &spheres_of(other(arm)),
                                    world_.base_pose(other(arm)), &o.trajectory, o.t0};
    if (planners::first_conflict(mine, theirs)) return false;
  }
  Motion& m = motion(arm);
  m.trajectory = std::move(trajectory);
  m.t0 = world_.time();
  m.active = true;
  m.spheres = std::move(spheres);
  return true;
}

bool SkillPlanner::motion_done(ArmId arm) const {
  const Motion& m = motion(arm);
  return !m.active || world_.time() - m.t0 >= m.trajectory.duration() + kMotionSettle;
}

void SkillPlanner::hold_all() {
  for (ArmId arm : {ArmId::kPusher, ArmId::kStacker}) {
    if (!owns(arm)) continue;
    motion(arm).active = false;
    const JointState js = world_.joint_state(arm);
    world_.command_arm(arm, js.q_ref, JointVector::Zero());
  }
}

SkillError SkillPlanner::wait_error(ArmId arm, const std::string& why) {
  return SkillError{kWaitForOtherArm, std::string(to_string(arm)) + " waits for the " + to_string(other(arm)) + " " + why};
}

SkillError SkillPlanner::failure_or_wait(ArmId arm, SkillError error) const {
  return other_moving(arm) ? wait_error(arm, "(" + error.message + ")") : error;
}

bool SkillPlanner::start_blocked(ArmId arm) const {
  const LineChecker lc(*this, arm, {}, {});
  return !lc.checker.is_valid(start_q(arm));
}

JointVector off_limits(const ArmModel& model, JointVector q) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  for (int i = 0; i < kNumJoints; ++i) {
    const JointLimits& l = model.limits[static_cast<size_t>(i)];
    if (q[i] > l.upper - kLimitRoom && q[i] - two_pi > l.lower + kLimitRoom) q[i] -= two_pi;
    else if (q[i] < l.lower + kLimitRoom && q[i] + two_pi < l.upper - kLimitRoom) q[i] += two_pi;
  }
  return q;
}

JointVector back_to_limits(const ArmModel& model, JointVector q) {
  for (int i = 0; i < kNumJoints; ++i) {
    const JointLimits& l = model.limits[static_cast<size_t>(i)];
    if (q[i] > l.upper && q[i] < l.upper + kLimitOvershoot) q[i] = l.upper;
    if (q[i] < l.lower && q[i] > l.lower - kLimitOvershoot) q[i] = l.lower;
  }
  return q;
}

JointVector SkillPlanner::goal_q(const JointVector& ik_q, const JointVector& q0) const {
  const JointVector q = unwrap_near(world_.model(), ik_q, q0);
  return def_.limit_room ? off_limits(world_.model(), q) : q;
}

JointVector SkillPlanner::start_q(ArmId arm) const {
  const JointVector q = world_.joint_state(arm).q;
  return def_.limit_room ? back_to_limits(world_.model(), q) : q;
}

const planners::ArmSpheres& SkillPlanner::spheres_of(ArmId arm) const {
  return arm == ArmId::kPusher ? pusher_spheres_ : stacker_spheres_;
}

std::vector<planners::ObstacleBox> SkillPlanner::obstacles(const std::set<uint32_t>& skip) const {
  WorldSnapshot snap;
  if (block_view_) snap.blocks = *block_view_;
  else snap.blocks = world_.blocks();
  return obstacle_boxes(world_.scene(), snap, skip);
}

planners::ObstacleArm SkillPlanner::other_arm_obstacle(ArmId arm) const {
  planners::ObstacleArm o;
  o.spheres = &spheres_of(arm);
  o.X_WB = world_.base_pose(arm);
  o.q = world_.joint_state(arm).q;
  o.name = to_string(arm);
  return o;
}

SkillPlanner::LineChecker::LineChecker(const SkillPlanner& p, ArmId arm, const std::set<uint32_t>& skip,
                                       const std::vector<Capsule>& attached, bool other_arm, double inflation)
    : spheres(planners::build_arm_spheres(p.world_.model(), p.world_.scene().arms[arm_index(arm)].tool, attached)),
      scene(p.obstacles(skip), other_arm ? std::vector<planners::ObstacleArm>{p.other_arm_obstacle(other(arm))}
                                         : std::vector<planners::ObstacleArm>{}),
      checker(spheres, p.world_.base_pose(arm), scene, inflation < 0.0 ? 0.5 * kLineMargin : inflation),
      motion(checker, kLineMargin) {}

planners::PlanRequest SkillPlanner::free_move_request(ArmId arm, const std::vector<Capsule>& attached,
                                                      const std::set<uint32_t>& skip) const {
  planners::PlanRequest req;
  req.arm.model = &world_.model();
  req.arm.X_WB = world_.base_pose(arm);
  req.arm.tool = world_.scene().arms[arm_index(arm)].tool;
  req.arm.attached = attached;
  const JointVector q0 = start_q(arm);
  req.start.assign(q0.data(), q0.data() + kNumJoints);
  req.obstacles = obstacles(skip);
  req.other_arms.push_back(other_arm_obstacle(other(arm)));
  req.options.max_iterations = def_.plan_iterations;
  req.options.timing.velocity_scale = def_.velocity_scale;
  req.options.timing.acceleration_scale = def_.acceleration_scale;
  return req;
}

bool SkillPlanner::lines_feasible(ArmId arm, JointVector q, Eigen::Isometry3d X_WT,
                                  const std::vector<Eigen::Vector3d>& follow_up,
                                  const std::set<uint32_t>& skip, bool other_arm,
                                  const std::optional<FollowUpGrip>& grip) const {
  const ArmModel& model = world_.model();
  const Eigen::Isometry3d X_FT = model.tool(world_.scene().arms[arm_index(arm)].tool).X_FT;
  const LineChecker lc(*this, arm, skip, {}, other_arm);
  std::optional<Capsule> held;  // the gripped block, in the flange frame
  for (size_t k = 0; k < follow_up.size(); ++k) {
    if (grip && k == grip->from_line)
      held = carried_block_capsule(world_.base_pose(arm) * fk_flange(model, q), grip->X_WB, grip->size);
    X_WT.translation() += follow_up[k];
    const planners::CartesianResult r =
        planners::plan_cartesian(model, world_.base_pose(arm), X_FT, q, X_WT, &lc.checker, &lc.motion);
    if (!r.ok()) return false;
    q = r.path.back();
  }
  if (!held) return true;
  std::set<uint32_t> held_skip = skip;
  held_skip.insert(grip->block);
  // the carry starts here: checked as the free move will check its start,
  // with room for the servos' error (a line's finer margin passed carries
  // that then started "in collision: upper_arm against tool")
  const double inflation = def_.carry_start_checked ? 0.5 * planners::PlanOptions{}.margin + kServoSlack : -1.0;
  return LineChecker(*this, arm, held_skip, {*held}, other_arm, inflation).checker.is_valid(q);
}

std::optional<SkillError> SkillPlanner::search_free(ArmId arm, const FreeMoveRequest& move,
                                                    planners::PlanRequest req, const SearchHooks& hooks) const {
  const std::vector<Eigen::Isometry3d>& goals = move.goals;
  const std::string& what = move.what;
  const std::vector<Eigen::Vector3d>& follow_up = move.follow_up;
  const std::vector<int>& tiers = move.tiers;
  if (!tiers.empty() && tiers.size() != goals.size()) throw std::invalid_argument("plan_free: one tier per goal");
  const ArmModel& model = world_.model();
  const JointVector q0 = start_q(arm);

  // every non-singular solution of every goal, ranked
  struct Candidate {
    int tier;
    double time;  // s of a straight joint move at the speed limits
    size_t goal;
    JointVector q;
  };
  const AnalyticIk ik(model);
  const Eigen::Isometry3d X_FT = model.tool(req.arm.tool).X_FT;
  std::vector<Candidate> candidates;
  for (size_t g = 0; g < goals.size(); ++g) {
    const AnalyticIkResult sols = ik.solve(req.arm.X_WB.inverse() * goals[g], X_FT);
    if (sols.status != IkStatus::kOk) continue;
    for (const IkSolution& s : sols.solutions) {
      if (s.singular) continue;
      const JointVector q = goal_q(s.q, q0);
      double time = 0.0;
      for (int i = 0; i < kNumJoints; ++i)
        time = std::max(time, std::abs(q[i] - q0[i]) / model.limits[static_cast<size_t>(i)].velocity);
      candidates.push_back({tiers.empty() ? 0 : tiers[g], time, g, q});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.tier != b.tier ? a.tier < b.tier : a.time < b.time;
  });

  std::string last_message = "no IK solution reaches it";
  std::string code = "no_ik";
  bool met_other = false;
  // Within a tier every candidate first gets a small budget
  // (TurnDef::plan_first_iterations): a goal walled off from the start (by
  // the tower, say) spends all of it before the next candidate is tried, and
  // a move the planner can make at all it makes in a few dozen iterations.
  // The whole budget goes to the tier's candidates that ran out, in the same
  // order, only when none of the tier got through; then the next tier.
  const int full_budget = req.options.max_iterations;
  const int first_budget = std::min(full_budget, std::max(1, def_.plan_first_iterations));
  for (size_t tier_begin = 0; tier_begin < candidates.size();) {
    size_t tier_end = tier_begin;
    while (tier_end < candidates.size() && candidates[tier_end].tier == candidates[tier_begin].tier) ++tier_end;
    std::vector<size_t> order, ran_out;
    for (size_t i = tier_begin; i < tier_end; ++i) order.push_back(i);
    for (int round = 0; round < 2; ++round) {
      if (round == 1) {
        if (ran_out.empty() || first_budget >= full_budget) break;
        order = ran_out;
      }
      req.options.max_iterations = round == 0 ? first_budget : full_budget;
      for (const size_t ci : order) {
        const Candidate& c = candidates[ci];
        if (round == 0 && !lines_feasible(arm, c.q, goals[c.goal], follow_up, move.line_skip, true, move.grip)) {
          code = "no_line";
          last_message = "no IK solution from which the following straight moves stay clear of singularities";
          continue;
        }
        req.goal = planners::JointGoal{std::vector<double>(c.q.data(), c.q.data() + kNumJoints)};
        req.options.seed = hooks.next_seed();
        const planners::PlanResult r = planners::plan(req);
        if (r.ok()) {
          if (hooks.accept(r, c.goal)) return std::nullopt;
          // it would meet the other arm on the way: another candidate, or wait
          met_other = true;
          continue;
        }
        if (r.status == planners::PlanStatus::kInvalidInput || r.status == planners::PlanStatus::kStartInCollision)
          return SkillError{planners::to_string(r.status), std::string(to_string(arm)) + " cannot " + what + ": " + r.message};
        code = r.status == planners::PlanStatus::kNoPath ? "no_path" : "goal_in_collision";
        last_message = r.message;
        if (round == 0 && r.status == planners::PlanStatus::kNoPath) ran_out.push_back(ci);
      }
    }
    tier_begin = tier_end;
  }
  if (met_other) return wait_error(arm, "to " + what);
  return failure_or_wait(arm, SkillError{code, std::string(to_string(arm)) + " cannot " + what + ": " + last_message});
}

std::optional<SkillError> SkillPlanner::plan_free(ArmId arm, const FreeMoveRequest& move, Eigen::Isometry3d* reached) {
  SearchHooks hooks;
  hooks.next_seed = [this] { return seed_ * 1000003u + static_cast<uint64_t>(plans_++); };
  hooks.accept = [&](const planners::PlanResult& r, size_t goal) {
    auto spheres = std::make_shared<const planners::ArmSpheres>(
        planners::build_arm_spheres(world_.model(), world_.scene().arms[arm_index(arm)].tool, move.attached));
    if (!start_motion(arm, r.trajectory, std::move(spheres))) return false;
    if (reached) *reached = move.goals[goal];
    return true;
  };
  return search_free(arm, move, free_move_request(arm, move.attached, move.skip), hooks);
}

std::optional<SkillError> SkillPlanner::can_plan_free(ArmId arm, const FreeMoveRequest& move,
                                                      const JointVector& other_q) const {
  planners::PlanRequest req = free_move_request(arm, move.attached, move.skip);
  req.other_arms.front().q = other_q;
  // its own seeds, drawn apart from the plans' (the trial moves nothing and
  // changes no later plan)
  uint64_t trials = 0;
  SearchHooks hooks;
  hooks.next_seed = [&] { return (seed_ ^ 0x7e57ULL) * 1000003u + trials++; };
  hooks.accept = [](const planners::PlanResult&, size_t) { return true; };
  return search_free(arm, move, std::move(req), hooks);
}

bool SkillPlanner::reachable(ArmId arm, const Eigen::Isometry3d& goal, const std::vector<Eigen::Vector3d>& follow_up,
                             const std::set<uint32_t>& line_skip, bool other_arm,
                             const std::optional<FollowUpGrip>& grip) const {
  const ArmModel& model = world_.model();
  const AnalyticIk ik(model);
  const Eigen::Isometry3d X_FT = model.tool(world_.scene().arms[arm_index(arm)].tool).X_FT;
  const AnalyticIkResult sols = ik.solve(world_.base_pose(arm).inverse() * goal, X_FT);
  if (sols.status != IkStatus::kOk) return false;
  const JointVector q0 = start_q(arm);
  for (const IkSolution& s : sols.solutions)
    if (!s.singular && lines_feasible(arm, goal_q(s.q, q0), goal, follow_up, line_skip, other_arm, grip))
      return true;
  return false;
}

std::optional<SkillError> SkillPlanner::plan_home(ArmId arm, const std::vector<Capsule>& attached) {
  planners::PlanRequest req = free_move_request(arm, attached, {});
  const JointVector home = world_.scene().arms[arm_index(arm)].q_home;
  req.goal = planners::JointGoal{std::vector<double>(home.data(), home.data() + kNumJoints)};
  req.options.seed = seed_ * 1000003u + static_cast<uint64_t>(plans_++);
  const planners::PlanResult r = planners::plan(req);
  if (!r.ok())
    return failure_or_wait(arm, SkillError{"no_path", std::string(to_string(arm)) + " cannot return home: " + r.message});
  if (!start_motion(arm, r.trajectory, std::make_shared<const planners::ArmSpheres>(
                                           planners::build_arm_spheres(world_.model(), req.arm.tool, attached))))
    return wait_error(arm, "to return home");
  return std::nullopt;
}

std::optional<SkillError> SkillPlanner::plan_line(ArmId arm, const Eigen::Isometry3d& X_WT, double speed,
                                                  const std::string& what, const std::set<uint32_t>& skip,
                                                  const std::vector<Capsule>& attached) {
  const ArmModel& model = world_.model();
  const LineChecker lc(*this, arm, skip, attached);
  const ToolDef& tool = model.tool(world_.scene().arms[arm_index(arm)].tool);
  planners::CartesianOptions opt;
  opt.speed = speed;
  opt.accel = 4.0 * speed;
  const planners::CartesianResult r = planners::plan_cartesian(
      model, world_.base_pose(arm), tool.X_FT, start_q(arm), X_WT, &lc.checker, &lc.motion, opt);
  if (!r.ok()) {
    std::string why = r.message;
    // a start in collision says with what (the line's checker, as it judged)
    if (r.status == planners::CartesianStatus::kCollision && r.failed_sample == 0)
      if (const planners::CollisionReport c = lc.checker.first_collision(start_q(arm)); c.collision())
        why += ": " + planners::describe(c, model, lc.scene);
    return failure_or_wait(arm, SkillError{std::string("line_") + planners::to_string(r.status),
                                           std::string(to_string(arm)) + " cannot " + what +
                                               " in a straight line: " + why});
  }
  if (!start_motion(arm, r.trajectory, std::make_shared<const planners::ArmSpheres>(lc.spheres)))
    return wait_error(arm, "to " + what);
  return std::nullopt;
}

}  // namespace jenga::game
