#include "robots/kinematics.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "robots/lie.h"
#include "robots/model_io.h"

namespace jenga {
namespace {

constexpr double kExact = 1e-12;  // identities that involve a few products only
// central differences with h = 1e-6 have truncation O(h^2) ~ 1e-12 and rounding
// O(eps / h) ~ 1e-10: agreement to 1e-8 is tight but safe
constexpr double kFiniteDiffTol = 1e-8;
constexpr double kH = 1e-6;

JointVector random_q(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
  return q;
}

TEST(Kinematics, ZeroConfigurationGivesTheSeedsM) {
  const ArmModel& model = default_arm_model();
  Eigen::Matrix4d M;
  M << 0, 0, -1, -0.1941, 0, 1, 0, 0.025, 1, 0, 0, 0.6941, 0, 0, 0, 1;
  const Eigen::Isometry3d X = fk(model, JointVector::Zero(), model.tool("seed").X_FT);
  EXPECT_LT((X.matrix() - M).norm(), kExact);
}

TEST(Kinematics, HandWorkedConfigurations) {
  const ArmModel& model = default_arm_model();
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  // joint 1 by +90 deg turns the whole arm about z: flange (-0.1941, 0, 0.6941) -> (0, -0.1941, 0.6941)
  JointVector q = JointVector::Zero();
  q[0] = std::numbers::pi / 2;
  EXPECT_LT((fk(model, q, I).translation() - Eigen::Vector3d(0, -0.1941, 0.6941)).norm(), kExact);
  // joint 2 by +90 deg about -x through (-0.12, 0, 0.152): the upright arm falls toward +y;
  // a point (x, 0, z) goes to (x, z - 0.152, 0.152) since rotation about -x by +90 takes +z to +y
  q = JointVector::Zero();
  q[1] = std::numbers::pi / 2;
  EXPECT_LT((fk(model, q, I).translation() - Eigen::Vector3d(-0.1941, 0.6941 - 0.152, 0.152)).norm(), kExact);
  // joint 5 by +90 deg about z through x = -0.11: the flange offset (-0.0841, 0) along x swings to -y
  q = JointVector::Zero();
  q[4] = std::numbers::pi / 2;
  EXPECT_LT((fk(model, q, I).translation() - Eigen::Vector3d(-0.11, -0.0841, 0.6941)).norm(), kExact);
  // joint 6 spins the flange about its own axis: position unchanged, the seed's
  // off-axis tool point (y = 0.025) swings about that axis
  q = JointVector::Zero();
  q[5] = std::numbers::pi;
  EXPECT_LT((fk(model, q, I).translation() - model.M_flange.translation()).norm(), kExact);
  EXPECT_NEAR(fk(model, q, model.tool("seed").X_FT).translation().y(), -0.025, kExact);
}

TEST(Kinematics, LinkFramesFollowTheChain) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 rng(3);
  for (int n = 0; n < 100; ++n) {
    const JointVector q = random_q(rng);
    const LinkPoses L = fk_links(model, q);
    EXPECT_LT((L.X_BF.matrix() - fk_flange(model, q).matrix()).norm(), kExact);
    EXPECT_LT((L.X_BL[0].matrix() - Eigen::Matrix4d::Identity()).norm(), kExact);
    // each link frame origin sits on its joint's axis, which is fixed in the previous link:
    // the joint point moves rigidly with link i-1
    for (int i = 1; i <= kNumJoints; ++i) {
      const Eigen::Vector3d p_prev =
          L.X_BL[i - 1] * (model.M_link[i - 1].inverse() * model.joint_point[i - 1]);
      EXPECT_LT((L.X_BL[i].translation() - p_prev).norm(), 1e-12) << "link " << i;
    }
  }
}

// d/dq_k of FK, as a space twist: [V] = dX X^-1
Jacobian finite_difference_space_jacobian(const ArmModel& model, const JointVector& q) {
  Jacobian J;
  const Eigen::Isometry3d X0 = fk_flange(model, q);
  for (int k = 0; k < kNumJoints; ++k) {
    JointVector qp = q, qm = q;
    qp[k] += kH;
    qm[k] -= kH;
    const Eigen::Matrix4d dX = (fk_flange(model, qp).matrix() - fk_flange(model, qm).matrix()) / (2 * kH);
    const Eigen::Matrix4d V = dX * X0.inverse().matrix();
    J.col(k) << V(2, 1), V(0, 2), V(1, 0), V(0, 3), V(1, 3), V(2, 3);
  }
  return J;
}

TEST(Kinematics, SpaceJacobianMatchesFiniteDifferences) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 rng(11);
  for (int n = 0; n < 200; ++n) {
    const JointVector q = random_q(rng);
    const Jacobian J = jacobian_space(model, q);
    EXPECT_LT((J - finite_difference_space_jacobian(model, q)).cwiseAbs().maxCoeff(), kFiniteDiffTol);
  }
}

TEST(Kinematics, BodyJacobianMatchesFiniteDifferencesInTheToolFrame) {
  const ArmModel& model = default_arm_model();
  const Eigen::Isometry3d X_FT = model.tool("stick").X_FT;
  std::mt19937_64 rng(12);
  for (int n = 0; n < 200; ++n) {
    const JointVector q = random_q(rng);
    const Jacobian Jb = jacobian_body(model, q, X_FT);
    const Eigen::Isometry3d X0 = fk(model, q, X_FT);
    for (int k = 0; k < kNumJoints; ++k) {
      JointVector qp = q, qm = q;
      qp[k] += kH;
      qm[k] -= kH;
      // [V_b] = X^-1 dX
      const Eigen::Matrix4d dX = (fk(model, qp, X_FT).matrix() - fk(model, qm, X_FT).matrix()) / (2 * kH);
      const Eigen::Matrix4d V = X0.inverse().matrix() * dX;
      Vector6d col;
      col << V(2, 1), V(0, 2), V(1, 0), V(0, 3), V(1, 3), V(2, 3);
      EXPECT_LT((Jb.col(k) - col).cwiseAbs().maxCoeff(), kFiniteDiffTol);
    }
  }
}

TEST(Kinematics, JacobianIsSingularStraightUp) {
  const ArmModel& model = default_arm_model();
  EXPECT_LT(min_singular_value(jacobian_space(model, JointVector::Zero())), 1e-9);
  JointVector q;
  q << 0.3, -1.0, 1.2, -0.5, 1.0, 0.2;
  EXPECT_GT(min_singular_value(jacobian_space(model, q)), 1e-2);
}

}  // namespace
}  // namespace jenga
