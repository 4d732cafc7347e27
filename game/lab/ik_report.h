// The IK report of lab mode (issue 9, POST /api/ik): every closed-form
// solution of a tool pose with what a user weighs it by (singular, within the
// joint limits, free of collision with the scene), the one nearest where the
// arm is, and the seed's Newton-Raphson beside it, each timed. Kinematics and
// the planner's collision check only: no JSON, no HTTP (web/ik_routes.cpp
// turns the report into the answer).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "planners/arm_checker.h"
#include "robots/ik.h"

namespace jenga::game {

struct IkReportInput {
  Eigen::Isometry3d X_BT =
      Eigen::Isometry3d::Identity();  // the target tool pose, in the arm's base frame
  Eigen::Isometry3d X_FT = Eigen::Isometry3d::Identity();  // the tool in the flange frame
  JointVector q_current =
      JointVector::Zero();                   // where the arm is: solutions are unwrapped toward it
  JointVector q_seed = JointVector::Zero();  // Newton-Raphson starts here
  uint64_t newton_seed = 1;                  // the generator of Newton-Raphson's random restarts
};

// one closed-form solution
struct IkReportSolution {
  JointVector q = JointVector::Zero();  // shifted by multiples of 2 pi toward q_current
  bool singular = false;
  double singularity = 0.0;  // the smallest determinant factor (robots/ik.h)
  double sigma_min = 0.0;    // smallest singular value of J_s at q (NaN if the SVD gave none)
  double residual = 0.0;     // the FK check's pose error
  bool in_limits = false;
  bool collision_free = false;
  std::string collision;               // what collides, in words, when not free
  double distance_from_current = 0.0;  // ||q - q_current||, rad
};

struct NewtonReport {
  IkStatus status = IkStatus::kOk;
  int iterations = 0;
  int restarts = 0;
  double error =
      0.0;  // converged: the pose error of its answer by FK; else the residual where it stopped
  double microseconds = 0.0;
  JointVector start = JointVector::Zero();
  std::string message;
  std::optional<JointVector> q;  // when converged
  bool singular = false;         // of q
};

struct IkReport {
  IkStatus status = IkStatus::kOk;          // the closed form's
  std::string message;                      // the closed form's words when not kOk
  double distance_outside = 0.0;            // m outside the workspace when kUnreachable
  bool only_singular = false;               // every solution is singular
  double closed_form_microseconds = 0.0;    // all solutions, each verified by FK
  std::vector<IkReportSolution> solutions;  // the closed form's order; empty unless kOk
  std::optional<size_t> nearest;            // into solutions: the one nearest q_current
  NewtonReport newton;                      // always run, also for an unreachable pose
};

// `checker` is the arm's collision check against the scene as it stands
// (the other arm, the blocks, the table)
IkReport ik_report(const ArmModel& model, const planners::ArmChecker& checker,
                   const IkReportInput& input);

}  // namespace jenga::game
