// Fixed-size math types shared by robots/ and planners/.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace jenga {

constexpr int kNumJoints = 6;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
// joint-space vector of one UR3 (rad, rad/s, ...)
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
// twist [omega; v] in the Modern Robotics order (angular first)
using Twist = Vector6d;

}  // namespace jenga
