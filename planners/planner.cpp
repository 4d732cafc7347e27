#include "planners/planner.h"

#include <chrono>
#include <cmath>
#include <random>

#include "planners/motion_validator.h"
#include "robots/ik.h"

namespace jenga::planners {

namespace {

PlanResult failure(PlanStatus s, std::string message) {
  PlanResult r;
  r.status = s;
  r.message = std::move(message);
  return r;
}

// the first problem with the request, naming the field, or "" if none
std::string validate(const PlanRequest& req) {
  if (req.arm.model == nullptr) return "arm.model: null";
  if (!is_valid_pose(req.arm.X_WB)) return "arm.X_WB: not a finite rigid transform";
  bool known_tool = false;
  for (const ToolDef& t : req.arm.model->tools) known_tool |= t.name == req.arm.tool;
  if (!known_tool) return "arm.tool: unknown tool '" + req.arm.tool + "'";
  auto joints = [&](const std::vector<double>& q, const std::string& field) -> std::string {
    if (q.size() != kNumJoints)
      return field + ": expected 6 joint angles, got " + std::to_string(q.size());
    for (size_t i = 0; i < q.size(); ++i)
      if (!std::isfinite(q[i])) return field + "[" + std::to_string(i) + "]: not finite";
    return "";
  };
  if (auto e = joints(req.start, "start"); !e.empty()) return e;
  if (const auto* g = std::get_if<JointGoal>(&req.goal)) {
    if (auto e = joints(g->q, "goal.q"); !e.empty()) return e;
  } else if (!is_valid_pose(std::get<PoseGoal>(req.goal).X_WT)) {
    return "goal.X_WT: not a finite rigid transform";
  }
  for (size_t i = 0; i < req.obstacles.size(); ++i) {
    const ObstacleBox& b = req.obstacles[i];
    if (!is_valid_pose(b.X_WO)) return "obstacles[" + std::to_string(i) + "].X_WO: not a finite rigid transform";
    if (!b.half_extents.allFinite() || (b.half_extents.array() < 0).any())
      return "obstacles[" + std::to_string(i) + "].half_extents: must be finite and >= 0";
  }
  for (size_t i = 0; i < req.other_arms.size(); ++i) {
    const ObstacleArm& a = req.other_arms[i];
    if (a.spheres == nullptr) return "other_arms[" + std::to_string(i) + "].spheres: null";
    if (!a.q.allFinite()) return "other_arms[" + std::to_string(i) + "].q: not finite";
    if (!is_valid_pose(a.X_WB)) return "other_arms[" + std::to_string(i) + "].X_WB: not a finite rigid transform";
  }
  const PlanOptions& o = req.options;
  if (o.max_iterations < 0) return "options.max_iterations: must be >= 0";
  if (!(o.margin > 0.0) || !std::isfinite(o.margin)) return "options.margin: must be positive";
  if (!(o.range > 0.0) || !std::isfinite(o.range)) return "options.range: must be positive";
  if (!(o.goal_bias >= 0.0 && o.goal_bias <= 1.0)) return "options.goal_bias: must be in [0, 1]";
  if (o.shortcut_iterations < 0) return "options.shortcut_iterations: must be >= 0";
  if (!(o.timing.velocity_scale > 0.0 && o.timing.velocity_scale <= 1.0)) return "options.timing.velocity_scale: must be in (0, 1]";
  if (!(o.timing.acceleration_scale > 0.0 && o.timing.acceleration_scale <= 1.0))
    return "options.timing.acceleration_scale: must be in (0, 1]";
  if (!o.sample_lower.allFinite() || !o.sample_upper.allFinite() || (o.sample_lower.array() >= o.sample_upper.array()).any())
    return "options.sample_lower/upper: must be finite with lower < upper";
  return "";
}

JointVector to_joints(const std::vector<double>& v) {
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = v[i];
  return q;
}

}  // namespace

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kInvalidInput: return "invalid input";
    case PlanStatus::kStartInCollision: return "start in collision";
    case PlanStatus::kGoalInCollision: return "goal in collision";
    case PlanStatus::kGoalUnreachable: return "goal unreachable";
    case PlanStatus::kNoPath: return "no path within the iteration budget";
  }
  return "unknown";
}

PlanResult plan(const PlanRequest& req) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string e = validate(req); !e.empty()) return failure(PlanStatus::kInvalidInput, e);
  const ArmModel& model = *req.arm.model;
  const PlanOptions& o = req.options;

  const ArmSpheres spheres = build_arm_spheres(model, req.arm.tool, req.arm.attached);
  const CollisionWorld world(req.obstacles, req.other_arms);
  const ArmChecker checker(spheres, req.arm.X_WB, world, 0.5 * o.margin);
  const SphereMotionValidator motion(checker, o.margin);
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  const JointVector start = to_joints(req.start);
  if (const CollisionReport c = checker.first_collision(start); c.collision()) {
    PlanResult r = failure(PlanStatus::kStartInCollision, "start in collision: " + describe(c, model, world));
    r.collision = c;
    return r;
  }

  // the goal in joints: given, or the best IK solution of the pose
  PlanResult result;
  JointVector goal;
  std::vector<JointVector> goals;  // a pose goal: every free IK solution, nearest the start first
  if (const auto* g = std::get_if<JointGoal>(&req.goal)) {
    goal = to_joints(g->q);
    goals = {goal};
    if (const CollisionReport c = checker.first_collision(goal); c.collision()) {
      PlanResult r = failure(PlanStatus::kGoalInCollision, "goal in collision: " + describe(c, model, world));
      r.collision = c;
      return r;
    }
  } else {
    const AnalyticIk ik(model);
    const Eigen::Isometry3d X_BT = req.arm.X_WB.inverse() * std::get<PoseGoal>(req.goal).X_WT;
    const AnalyticIkResult sol = ik.solve(X_BT, model.tool(req.arm.tool).X_FT);
    result.stats.ik_solutions = static_cast<int>(sol.solutions.size());
    if (sol.solutions.empty())
      return failure(PlanStatus::kGoalUnreachable,
                     "goal pose unreachable: " + std::to_string(sol.distance_outside) + " m outside the workspace");
    // unwrap each toward the start and keep the collision-free ones, nearest first
    std::vector<std::pair<double, JointVector>> free;
    CollisionReport first_report;
    bool any_in_limits = false;
    for (const IkSolution& s : sol.solutions) {
      const JointVector q = unwrap_near(model, s.q, start);
      if (!model.within_limits(q)) continue;
      any_in_limits = true;
      const CollisionReport c = checker.first_collision(q);
      if (c.collision()) {
        if (!first_report.collision()) first_report = c;
        continue;
      }
      free.push_back({(q - start).norm(), q});
    }
    result.stats.ik_free_solutions = static_cast<int>(free.size());
    if (!any_in_limits) return failure(PlanStatus::kGoalUnreachable, "every IK solution of the goal pose is outside the joint limits");
    if (free.empty()) {
      PlanResult r = failure(PlanStatus::kGoalInCollision,
                             "every IK solution of the goal pose is in collision, e.g. " + describe(first_report, model, world));
      r.collision = first_report;
      r.stats.ik_solutions = result.stats.ik_solutions;
      return r;
    }
    std::stable_sort(free.begin(), free.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& f : free) goals.push_back(f.second);
    goal = goals.front();
  }
  result.goal_q = goal;

  RrtOptions ro;
  ro.max_iterations = o.max_iterations;
  ro.range = o.range;
  ro.goal_bias = o.goal_bias;
  // the sampling box, widened to hold both ends and clipped to the limits
  for (int i = 0; i < kNumJoints; ++i) {
    ro.lower[i] = std::max(model.limits[i].lower, std::min(o.sample_lower[i], start[i]));
    ro.upper[i] = std::min(model.limits[i].upper, std::max(o.sample_upper[i], start[i]));
    for (const JointVector& g : goals) {
      ro.lower[i] = std::max(model.limits[i].lower, std::min(ro.lower[i], g[i]));
      ro.upper[i] = std::min(model.limits[i].upper, std::max(ro.upper[i], g[i]));
    }
  }
  std::mt19937_64 rng(o.seed);
  const RrtResult rrt = rrt_connect(start, goals, checker, motion, ro, rng);
  if (rrt.goal_index >= 0) goal = goals[rrt.goal_index];
  result.goal_q = goal;
  result.stats.rrt = rrt.stats;
  if (rrt.status != RrtStatus::kSolved) {
    result.status = PlanStatus::kNoPath;
    result.message = "no path found within " + std::to_string(o.max_iterations) + " iterations (" +
                     std::to_string(rrt.stats.start_tree_nodes + rrt.stats.goal_tree_nodes) + " nodes)";
    result.stats.checks = checker.checks();
    result.stats.seconds = seconds();
    return result;
  }
  result.stats.raw_waypoints = static_cast<int>(rrt.path.size());
  ShortcutOptions so;
  so.iterations = o.shortcut_iterations;
  for (int i = 0; i < kNumJoints; ++i) {
    so.max_velocity[i] = model.limits[static_cast<size_t>(i)].velocity * o.timing.velocity_scale;
    so.max_acceleration[i] = model.limits[static_cast<size_t>(i)].acceleration * o.timing.acceleration_scale;
  }
  result.path = shortcut_path(rrt.path, motion, so, rng);
  result.stats.waypoints = static_cast<int>(result.path.size());
  result.trajectory = time_parameterize(result.path, model, o.timing);
  result.length = path_length(result.path);
  result.duration = result.trajectory.duration();
  result.stats.checks = checker.checks();
  result.stats.seconds = seconds();
  result.message = "ok";
  return result;
}

}  // namespace jenga::planners
