// Test helper: drives an arm's tool along straight Cartesian lines by the
// closed-form IK, one joint reference per step (the nearest solution to the
// previous one), as the game's Cartesian segments will. Header-only.
#pragma once

#include <functional>
#include <optional>

#include "engine/physics/world.h"
#include "robots/ik.h"
#include "robots/kinematics.h"

namespace jenga::testing {

class ArmDriver {
 public:
  ArmDriver(World& world, ArmId arm)
      : world_(world),
        arm_(arm),
        ik_(world.model()),
        X_FT_(
            world.model().tool(world.scene().arms[static_cast<size_t>(arm_index(arm))].tool).X_FT),
        q_(world.joint_state(arm).q_ref) {}

  // the joints for a tool pose in the world, nearest to `near`
  std::optional<JointVector> solve(const Eigen::Isometry3d& X_WT, const JointVector& near) const {
    const Eigen::Isometry3d X_BT = world_.base_pose(arm_).inverse() * X_WT;
    AnalyticIkResult r = ik_.solve(X_BT, X_FT_);
    const auto i = nearest_solution(world_.model(), r.solutions, near);
    if (!i) return std::nullopt;
    return r.solutions[*i].q;
  }

  // the commanded tool pose (FK of the reference)
  Eigen::Isometry3d reference_pose() const {
    return world_.base_pose(arm_) * fk(world_.model(), q_, X_FT_);
  }

  // tool along the line from the commanded pose to X_goal in `duration`
  // (smoothstep timing, slerp), stepping the world; false if IK fails or a
  // joint would jump (a branch change)
  bool line_to(const Eigen::Isometry3d& X_goal, double duration,
               const std::function<void()>& per_step = {}, bool constant_speed = false) {
    const Eigen::Isometry3d X_start = reference_pose();
    const Eigen::Quaterniond r0(X_start.linear()), r1(X_goal.linear());
    const double dt = world_.dt();
    const int steps = std::max(1, static_cast<int>(std::ceil(duration / dt)));
    auto pose_at = [&](int k) {
      const double s = std::min(1.0, static_cast<double>(k) / steps);
      const double b = constant_speed ? s : s * s * (3.0 - 2.0 * s);
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = r0.slerp(b, r1).toRotationMatrix();
      X.translation() = (1.0 - b) * X_start.translation() + b * X_goal.translation();
      return X;
    };
    // a larger joint change in one step than this is a jump between IK branches
    constexpr double kMaxJointStep = 0.05;  // rad per 2 ms step = 25 rad/s
    JointVector q_now = q_;
    for (int k = 0; k < steps; ++k) {
      const auto q_next = solve(pose_at(k + 1), q_now);
      if (!q_next || (*q_next - q_now).cwiseAbs().maxCoeff() > kMaxJointStep) return false;
      world_.command_arm(arm_, q_now, (*q_next - q_now) / dt);
      if (per_step) per_step();
      world_.step();
      q_now = *q_next;
    }
    q_ = q_now;
    world_.command_arm(arm_, q_, JointVector::Zero());
    return true;
  }

  // joints from the reference to the IK of X_goal (nearest branch) in
  // `duration`, smoothstep in joint space; false if unreachable
  bool joint_to(const Eigen::Isometry3d& X_goal, double duration) {
    const auto q_goal = solve(X_goal, q_);
    if (!q_goal) return false;
    const JointVector q0 = q_;
    const double dt = world_.dt();
    const int steps = std::max(1, static_cast<int>(std::ceil(duration / dt)));
    auto at = [&](int k) {
      const double s = std::min(1.0, static_cast<double>(k) / steps);
      return JointVector(q0 + s * s * (3.0 - 2.0 * s) * (*q_goal - q0));
    };
    for (int k = 0; k < steps; ++k) {
      world_.command_arm(arm_, at(k), (at(k + 1) - at(k)) / dt);
      world_.step();
    }
    q_ = *q_goal;
    world_.command_arm(arm_, q_, JointVector::Zero());
    return true;
  }

  void hold(double seconds, const std::function<void()>& per_step = {}) {
    world_.command_arm(arm_, q_, JointVector::Zero());
    const int steps = static_cast<int>(std::ceil(seconds / world_.dt()));
    for (int k = 0; k < steps; ++k) {
      if (per_step) per_step();
      world_.step();
    }
  }

 private:
  World& world_;
  ArmId arm_;
  AnalyticIk ik_;
  Eigen::Isometry3d X_FT_;
  JointVector q_;
};

// a tool pose with its z axis along `z_W`, x axis as near `x_hint_W` as allowed
inline Eigen::Isometry3d tool_pose_W(const Eigen::Vector3d& p_W, const Eigen::Vector3d& z_W,
                                     const Eigen::Vector3d& x_hint_W) {
  const Eigen::Vector3d z = z_W.normalized();
  const Eigen::Vector3d x = (x_hint_W - x_hint_W.dot(z) * z).normalized();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = z.cross(x);
  X.linear().col(2) = z;
  X.translation() = p_W;
  return X;
}

}  // namespace jenga::testing
