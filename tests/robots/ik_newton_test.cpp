#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "robots/ik.h"
#include "robots/kinematics.h"
#include "robots/lie.h"
#include "robots/model_io.h"

namespace jenga {
namespace {

constexpr double kNewtonTol = 1e-6;  // the target for the seed's method
constexpr int kSamples = 10000;

JointVector random_q(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
  return q;
}

TEST(NewtonIk, ReachesEveryReachablePoseFromZero) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 poses(20261212), restarts(99);
  int ok = 0, iterations = 0;
  for (int n = 0; n < kSamples; ++n) {
    const JointVector q = random_q(poses);
    const Eigen::Isometry3d X = fk_flange(model, q);
    const NewtonIkResult r = ik_newton(model, X, Eigen::Isometry3d::Identity(), JointVector::Zero(), restarts);
    if (r.status == IkStatus::kOk) {
      ++ok;
      EXPECT_LT(pose_error(X, fk_flange(model, r.solution.q)), kNewtonTol);
      EXPECT_TRUE(model.within_limits(r.solution.q));
    }
    iterations += r.iterations;
  }
  RecordProperty("mean_iterations", std::to_string(double(iterations) / kSamples));
  EXPECT_EQ(ok, kSamples);
}

TEST(NewtonIk, FromNearbyStartConvergesToTheNearbySolution) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 rng(4), restarts(1);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (int n = 0; n < 500; ++n) {
    const JointVector q = random_q(rng);
    JointVector start = q;
    for (int i = 0; i < kNumJoints; ++i) start[i] += noise(rng);
    const NewtonIkResult r =
        ik_newton(model, fk_flange(model, q), Eigen::Isometry3d::Identity(), start, restarts);
    ASSERT_EQ(r.status, IkStatus::kOk);
    EXPECT_EQ(r.restarts, 0);
    if (min_singular_value(jacobian_space(model, q)) > 0.05) {
      EXPECT_LT((r.solution.q - q).norm(), 1e-6);
    }
  }
}

TEST(NewtonIk, UnreachablePoseSaysNoSolution) {
  const ArmModel& model = default_arm_model();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << 2.0, 0.0, 0.3;
  std::mt19937_64 rng(1);
  NewtonIkOptions opt;
  opt.max_restarts = 3;
  const NewtonIkResult r = ik_newton(model, X, Eigen::Isometry3d::Identity(), JointVector::Zero(), rng, opt);
  EXPECT_EQ(r.status, IkStatus::kUnreachable);
  EXPECT_EQ(r.restarts, 3);
  EXPECT_EQ(r.iterations, 4 * opt.max_iterations);
  EXPECT_FALSE(r.message.empty());
}

TEST(NewtonIk, SameSeedSameAnswer) {
  const ArmModel& model = default_arm_model();
  JointVector q;
  q << 2.0, -2.5, 2.0, 1.0, -2.0, 3.0;
  const Eigen::Isometry3d X = fk_flange(model, q);
  std::mt19937_64 a(42), b(42);
  const NewtonIkResult ra = ik_newton(model, X, Eigen::Isometry3d::Identity(), JointVector::Zero(), a);
  const NewtonIkResult rb = ik_newton(model, X, Eigen::Isometry3d::Identity(), JointVector::Zero(), b);
  EXPECT_EQ(ra.iterations, rb.iterations);
  EXPECT_EQ(ra.solution.q, rb.solution.q);
}

TEST(NewtonIk, RejectsNonFiniteInput) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 rng(1);
  JointVector start = JointVector::Zero();
  start[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ik_newton(model, model.M_flange, Eigen::Isometry3d::Identity(), start, rng).status,
            IkStatus::kInvalidInput);
}

}  // namespace
}  // namespace jenga
