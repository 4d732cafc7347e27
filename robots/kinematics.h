// Forward kinematics by the product of exponentials in the space form
// (seed II.B): X_BT(q) = exp([S1]q1) ... exp([S6]q6) M, and the space and
// body Jacobians (seed III.A). All poses are in the arm's base frame B.
#pragma once

#include <array>

#include "robots/arm_model.h"

namespace jenga {

using Jacobian = Matrix6d;  // columns are joint twists, [omega; v]

// every link frame and the flange, in the base frame
struct LinkPoses {
  std::array<Eigen::Isometry3d, kNumJoints + 1> X_BL;  // [0] base ... [6] wrist 3
  Eigen::Isometry3d X_BF = Eigen::Isometry3d::Identity();  // flange
};

// flange pose X_BF(q)
Eigen::Isometry3d fk_flange(const ArmModel& model, const JointVector& q);
// tool pose X_BT(q) = X_BF(q) X_FT
Eigen::Isometry3d fk(const ArmModel& model, const JointVector& q, const Eigen::Isometry3d& X_FT);
// every link frame at q
LinkPoses fk_links(const ArmModel& model, const JointVector& q);

// space Jacobian J_s(q): V_s = J_s qdot, column k = Ad(e^[S1]q1...e^[Sk-1]qk-1) S_k
Jacobian jacobian_space(const ArmModel& model, const JointVector& q);
// body Jacobian of the tool frame: J_b = Ad(X_BT^-1) J_s
Jacobian jacobian_body(const ArmModel& model, const JointVector& q, const Eigen::Isometry3d& X_FT);

// smallest singular value of J_s, a measure of distance from a singularity
// (of the linear and angular parts scaled as they come, m and rad)
double min_singular_value(const Jacobian& J);

}  // namespace jenga
