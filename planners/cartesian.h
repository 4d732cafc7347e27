// Straight tool-frame lines (approach, push, pull, retreat) through the
// closed-form IK: the pose is interpolated from the current tool pose to the
// goal (position linearly, orientation by slerp) at a stated resolution, each
// sample solved with every IK solution and the one nearest the previous
// configuration kept. The line fails clearly, with the sample where it
// failed, when no solution exists, a joint limit is hit, the arm comes near a
// singularity (smallest singular value of J_s) or the nearest solution jumps
// (a branch change: the line crossed a singularity between samples).
#pragma once

#include <string>
#include <vector>

#include "planners/trajectory.h"
#include "planners/validity.h"

namespace jenga::planners {

struct CartesianOptions {
  double step = 0.001;        // m of tool travel between IK samples
  double angle_step = 0.01;   // rad of tool rotation between IK samples
  // a joint moving more than this between two samples 1 mm apart is a jump:
  // away from singularities a 1 mm step moves a joint by ~0.01 rad (lever >= 0.1 m)
  double max_joint_step = 0.1;  // rad
  // nearer a singularity than this (sigma_min of J_s) is refused: joint speeds
  // grow as 1 / sigma_min there
  double min_sigma = 0.005;
  double speed = 0.05;  // m/s peak tool speed along the line
  double accel = 0.25;  // m/s^2
  TimingOptions timing;
};

enum class CartesianStatus { kOk, kInvalidInput, kUnreachable, kJointLimit, kSingular, kJump, kCollision };
const char* to_string(CartesianStatus s);

struct CartesianResult {
  CartesianStatus status = CartesianStatus::kOk;
  std::string message;
  int samples = 0;                 // number of pose samples of the line (incl. both ends)
  int failed_sample = -1;          // where it failed
  std::vector<JointVector> path;   // joint samples up to the failure (all on success)
  std::vector<double> u;           // arc parameter of each sample (m, plus angle x 0.1 m)
  Trajectory trajectory;           // on success
  bool ok() const { return status == CartesianStatus::kOk; }
};

// the line from fk(q_start) to X_WT_goal for the tool at X_FT on an arm based
// at X_WB. `checker` and `motion` may be null (no collision check); when set,
// every sample is checked and consecutive samples as a motion.
CartesianResult plan_cartesian(const ArmModel& model, const Eigen::Isometry3d& X_WB,
                               const Eigen::Isometry3d& X_FT, const JointVector& q_start,
                               const Eigen::Isometry3d& X_WT_goal, const ValidityChecker* checker,
                               const MotionValidator* motion, const CartesianOptions& options = {});

// a line of `displacement` (m) along the tool frame's own axes, e.g. (0, 0, 0.03)
// pushes 3 cm along the tool's z
CartesianResult plan_tool_offset(const ArmModel& model, const Eigen::Isometry3d& X_WB,
                                 const Eigen::Isometry3d& X_FT, const JointVector& q_start,
                                 const Eigen::Vector3d& displacement, const ValidityChecker* checker,
                                 const MotionValidator* motion, const CartesianOptions& options = {});

}  // namespace jenga::planners
