#include "robots/lie.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace jenga {
namespace {

constexpr double kTol = 1e-12;
constexpr double kLogTol = 1e-9;  // log near theta = pi loses a few digits

Twist random_twist(std::mt19937_64& rng, double max_angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> a(0.0, max_angle);
  Eigen::Vector3d w(n(rng), n(rng), n(rng));
  w = w.normalized() * a(rng);
  Twist V;
  V << w, n(rng), n(rng), n(rng);
  return V;
}

TEST(Lie, ExpOfRevoluteScrewRotatesAboutTheLine) {
  const Eigen::Vector3d a(0, 0, 1), p(1, 2, 0);
  const Eigen::Isometry3d X = exp_se3(revolute_screw(a, p), std::numbers::pi / 2);
  // the axis point is fixed, and (2, 2, 0) = p + x goes to p + y = (1, 3, 0)
  EXPECT_LT((X * p - p).norm(), kTol);
  EXPECT_LT((X * Eigen::Vector3d(2, 2, 0) - Eigen::Vector3d(1, 3, 0)).norm(), kTol);
}

TEST(Lie, LogInvertsExp) {
  std::mt19937_64 rng(5);
  for (int n = 0; n < 2000; ++n) {
    const Twist V = random_twist(rng, std::numbers::pi - 1e-3);
    const Eigen::Isometry3d X = exp_se3(V, 1.0);
    // exp_se3 takes a unit screw times theta; V's angular part is not unit, so
    // normalise: exp([V]) = exp([V/|w|] |w|)
    const double th = V.head<3>().norm();
    const Eigen::Isometry3d X2 = exp_se3(V / th, th);
    const Twist L = log_se3(X2);
    EXPECT_LT((L - V).norm(), kLogTol) << V.transpose();
    (void)X;
  }
}

TEST(Lie, LogNearPiKeepsTheAxis) {
  const Eigen::Vector3d w = Eigen::Vector3d(1, -2, 0.5).normalized();
  for (double th : {std::numbers::pi, std::numbers::pi - 1e-6, std::numbers::pi - 1e-3}) {
    const Eigen::Matrix3d R = exp_so3(w, th);
    const Eigen::Vector3d l = log_so3(R);
    EXPECT_NEAR(l.norm(), th, 1e-8);
    // at exactly pi, w and -w are the same rotation
    EXPECT_LT(std::min((l - w * th).norm(), (l + w * th).norm()), 1e-6);
    EXPECT_LT((exp_so3(l.normalized(), l.norm()) - R).norm(), 1e-9);
  }
}

TEST(Lie, AdjointMapsTwistsLikeConjugation) {
  std::mt19937_64 rng(9);
  for (int n = 0; n < 200; ++n) {
    const Twist S = random_twist(rng, 3.0);
    const double th = S.head<3>().norm();
    const Eigen::Isometry3d X = exp_se3(S / th, th);
    const Twist V = random_twist(rng, 1.0);
    // [Ad_X V] = X [V] X^-1
    auto hat = [](const Twist& t) {
      Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
      m.topLeftCorner<3, 3>() = skew(t.head<3>());
      m.topRightCorner<3, 1>() = t.tail<3>();
      return m;
    };
    const Eigen::Matrix4d lhs = hat(adjoint(X) * V);
    const Eigen::Matrix4d rhs = X.matrix() * hat(V) * X.inverse().matrix();
    EXPECT_LT((lhs - rhs).norm(), 1e-12);
  }
}

TEST(Lie, RpyRoundTrip) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-3.0, 3.0), p(-1.5, 1.5);
  for (int n = 0; n < 500; ++n) {
    const Eigen::Vector3d rpy(u(rng), p(rng), u(rng));
    const Eigen::Vector3d back = matrix_to_rpy(rpy_to_matrix(rpy.x(), rpy.y(), rpy.z()));
    EXPECT_LT((back - rpy).norm(), 1e-9);
  }
  // R = Rz(yaw) Ry(pitch) Rx(roll): yaw alone turns x into y
  EXPECT_LT((rpy_to_matrix(0, 0, std::numbers::pi / 2) * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), kTol);
}

TEST(Lie, WrapToPi) {
  EXPECT_NEAR(wrap_to_pi(3 * std::numbers::pi / 2), -std::numbers::pi / 2, kTol);
  EXPECT_NEAR(wrap_to_pi(-std::numbers::pi), std::numbers::pi, kTol);
  EXPECT_NEAR(wrap_to_pi(0.25), 0.25, kTol);
}

}  // namespace
}  // namespace jenga
