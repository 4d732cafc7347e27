// SE(3) and so(3) helpers for product-of-exponentials kinematics
// (Lynch & Park, Modern Robotics ch. 3; seed report II.B and III.A).
// Twists are [omega; v], angular part first.
#pragma once

#include "robots/types.h"

namespace jenga {

// [w] such that [w] x = w.cross(x)
Eigen::Matrix3d skew(const Eigen::Vector3d& w);

// rotation exp([w] theta) for a unit axis w (Rodrigues)
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w_unit, double theta);

// exp([S] theta) for a screw axis S = [w; v]; w unit (revolute) or zero (prismatic)
Eigen::Isometry3d exp_se3(const Twist& S, double theta);

// axis-angle vector w*theta of a rotation, theta in [0, pi]
Eigen::Vector3d log_so3(const Eigen::Matrix3d& R);

// the twist V (unit time) with exp([V]) = X
Twist log_se3(const Eigen::Isometry3d& X);

// Ad_X = [[R, 0], [[p]R, R]]: maps twists of frame B to frame A for X = X_AB
Matrix6d adjoint(const Eigen::Isometry3d& X);

// the screw axis of a revolute joint with unit axis a through point p: [a; -a x p]
Twist revolute_screw(const Eigen::Vector3d& a, const Eigen::Vector3d& p);

// R = Rz(yaw) Ry(pitch) Rx(roll)
Eigen::Matrix3d rpy_to_matrix(double roll, double pitch, double yaw);
// inverse of rpy_to_matrix, pitch in [-pi/2, pi/2]
Eigen::Vector3d matrix_to_rpy(const Eigen::Matrix3d& R);

// pose from position and roll/pitch/yaw
Eigen::Isometry3d make_pose(const Eigen::Vector3d& p, const Eigen::Vector3d& rpy);

// angle wrapped into (-pi, pi]
double wrap_to_pi(double angle);

}  // namespace jenga
