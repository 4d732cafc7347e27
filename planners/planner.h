// The planning entry point used by the game, the REST API and `jenga plan`:
// one request (start, goal as joints or a tool pose, obstacles, options), one
// result (a timed trajectory with its statistics, or a typed failure). Inputs
// are checked here, once, and a bad field is named (STYLE.md "Check inputs at
// the boundary"); the algorithms behind it trust their inputs.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "planners/arm_checker.h"
#include "planners/rrt_connect.h"
#include "planners/shortcut.h"
#include "planners/trajectory.h"

namespace jenga::planners {

// the arm being planned: model, base pose in the world, tool, carried capsules
struct ArmSetup {
  const ArmModel* model = nullptr;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  std::string tool = "flange";
  std::vector<Capsule> attached;  // e.g. a carried block, in the flange frame
};

struct JointGoal {
  std::vector<double> q;  // six joint angles (rad)
};
// a tool pose in the world: solved by the closed-form IK; among all solutions
// the collision-free one nearest the start (after unwrapping by 2 pi) is taken
struct PoseGoal {
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
};

struct PlanOptions {
  uint64_t seed = 1;
  int max_iterations = 20000;      // RRT-Connect budget (iterations, never time)
  double margin = 0.002;           // m of sphere travel between motion checks (motion_validator.h)
  double range = 1.5;              // rad, RRT-Connect step
  double goal_bias = 0.05;
  int shortcut_iterations = 60;
  TimingOptions timing;
  // sampling box of RRT-Connect, within the joint limits; defaults to +-pi
  JointVector sample_lower = JointVector::Constant(-3.141592653589793);
  JointVector sample_upper = JointVector::Constant(3.141592653589793);
};

struct PlanRequest {
  ArmSetup arm;
  std::vector<double> start;  // six joint angles (rad); a vector so a wrong count can be named
  std::variant<JointGoal, PoseGoal> goal;
  std::vector<ObstacleBox> obstacles;
  std::vector<ObstacleArm> other_arms;  // other arms at rest (see two_arm.h for moving ones)
  PlanOptions options;
};

enum class PlanStatus {
  kOk,
  kInvalidInput,     // `message` names the field
  kStartInCollision,
  kGoalInCollision,  // joint goal in collision, or every IK solution of a pose goal is
  kGoalUnreachable,  // pose goal outside the workspace or outside the joint limits
  kNoPath,           // RRT-Connect exhausted its iteration budget
};
const char* to_string(PlanStatus s);

struct PlanStats {
  RrtStats rrt;
  int raw_waypoints = 0;       // RRT-Connect's path
  int waypoints = 0;           // after shortcutting
  uint64_t checks = 0;         // configuration checks in total (IK choice, RRT, shortcut)
  double seconds = 0.0;        // wall time of the whole request, a statistic only
  int ik_solutions = 0;        // for a pose goal: solutions found / collision-free
  int ik_free_solutions = 0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kOk;
  std::string message;          // what failed and why, readable by a user
  JointVector goal_q = JointVector::Zero();
  std::vector<JointVector> path;  // waypoints, start ... goal (exact)
  Trajectory trajectory;
  double length = 0.0;          // rad, joint-space length of `path`
  double duration = 0.0;        // s
  PlanStats stats;
  CollisionReport collision;    // for k*InCollision: the first colliding pair
  bool ok() const { return status == PlanStatus::kOk; }
};

// builds the collision model, checks the request, plans, shortcuts, times
PlanResult plan(const PlanRequest& request);

}  // namespace jenga::planners
