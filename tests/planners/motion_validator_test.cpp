#include "planners/motion_validator.h"

#include <gtest/gtest.h>

#include <random>

#include "fine_check.h"
#include "planners/scene_boxes.h"
#include "robots/model_io.h"

namespace jenga::planners {
namespace {

constexpr double kRound = 1e-12;  // m, rounding of the sphere positions

JointVector random_q(std::mt19937_64& rng, double half = M_PI) {
  std::uniform_real_distribution<double> u(-half, half);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
  return q;
}

// the guarantee: at the chosen number of checks, no sphere moves more than the
// margin between consecutive checks, verified by an independent dense sampling
// (10 sub-steps per interval, summing the actual centre travel)
TEST(MotionValidator, NoSphereMovesMoreThanTheMarginBetweenChecks) {
  const ArmModel& model = default_arm_model();
  const ArmSpheres s = build_arm_spheres(model, "stick");
  const Eigen::Isometry3d X_WB = pusher_base();
  std::mt19937_64 rng(4);
  const double margin = kDefaultMargin;
  double worst = 0.0;
  for (int k = 0; k < 60; ++k) {
    const JointVector a = random_q(rng);
    const JointVector b = a + random_q(rng, 0.6);
    std::vector<double> params = motion_samples(s, a, b, margin);
    params.insert(params.begin(), 0.0);
    ASSERT_EQ(params.back(), 1.0);
    for (size_t j = 0; j + 1 < params.size(); ++j) {
      ASSERT_LT(params[j], params[j + 1]);
      std::vector<Ball> prev = world_balls(s, X_WB, a + (b - a) * params[j]);
      std::vector<double> travel(prev.size(), 0.0);
      constexpr int kSub = 10;
      for (int m = 1; m <= kSub; ++m) {
        const double u = params[j] + (params[j + 1] - params[j]) * m / kSub;
        const std::vector<Ball> w = world_balls(s, X_WB, a + (b - a) * u);
        for (size_t i = 0; i < w.size(); ++i) travel[i] += (w[i].c - prev[i].c).norm();
        prev = w;
      }
      for (double t : travel) {
        ASSERT_LE(t, margin + kRound);
        worst = std::max(worst, t);
      }
    }
  }
  // the bound is conservative but not absurdly so
  EXPECT_GT(worst, 0.2 * margin);
}

TEST(MotionValidator, RequiresInflationOfHalfTheMargin) {
  const ArmSpheres s = build_arm_spheres(default_arm_model(), "stick");
  const CollisionWorld world;
  const ArmChecker thin(s, Eigen::Isometry3d::Identity(), world, 0.0005);
  EXPECT_THROW(SphereMotionValidator(thin, 0.002), std::invalid_argument);
  const ArmChecker ok(s, Eigen::Isometry3d::Identity(), world, 0.001);
  EXPECT_NO_THROW(SphereMotionValidator(ok, 0.002));
}

// a thin wall that the seed's fixed step (s = 0 : 0.1 : 1) steps over is found
TEST(MotionValidator, FindsAThinWallTheSeedsFixedStepMisses) {
  const ArmModel& model = default_arm_model();
  const ArmSpheres s = build_arm_spheres(model, "stick");
  // at q = 0 the arm points up; turning joint 1 by 90 deg sweeps the tool
  // through a 2 mm plate placed at 45 deg
  const Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  const std::vector<Ball> w = world_balls(s, X_WB, JointVector::Zero());
  const Ball tip = w[s.bodies[kToolBody].first + s.bodies[kToolBody].count - 1];
  const double radius = std::hypot(tip.c.x(), tip.c.y());
  const ObstacleBox plate = make_box(Eigen::Vector3d(radius * std::cos(-M_PI / 4 - M_PI / 2), radius * std::sin(-M_PI / 4 - M_PI / 2), tip.c.z()),
                                     {0.002, 0.002, 0.002}, 0.0, 1, "plate");
  const CollisionWorld world({plate}, {});
  const ArmChecker checker(s, X_WB, world, 0.001);
  const SphereMotionValidator motion(checker, 0.002);
  const JointVector a = JointVector::Zero();
  JointVector b = a;
  b[0] = 10.0 * (M_PI / 4) / 4.5;  // the plate lies midway between two of the seed's samples
  bool seed_found = false;
  for (int k = 0; k <= 10; ++k) seed_found |= !checker.is_valid(a + (b - a) * (k / 10.0));
  EXPECT_FALSE(seed_found) << "the test wants a wall the fixed step misses";
  EXPECT_FALSE(motion.check_motion(a, b));
  EXPECT_EQ(motion.motions(), 1u);
}

// every sample of a validated segment is free under the brute-force check
TEST(MotionValidator, ValidSegmentsAreFreeUnderAFineCheck) {
  const ArmModel& model = default_arm_model();
  const ArmSpheres s = build_arm_spheres(model, "stick");
  const std::vector<ObstacleBox> boxes = scene_boxes();
  const CollisionWorld world(boxes, {});
  const ArmChecker checker(s, pusher_base(), world, 0.001);
  const SphereMotionValidator motion(checker, 0.002);
  std::mt19937_64 rng(8);
  int valid = 0;
  for (int k = 0; k < 300 && valid < 6; ++k) {
    const JointVector a = random_q(rng);
    if (!checker.is_valid(a)) continue;
    const JointVector b = a + random_q(rng, 0.3);
    if (!motion.check_motion(a, b)) continue;
    ++valid;
    // ten times the checks, uniformly: the brute force sees at least ten
    // samples per checked interval on average
    const int n = 10 * motion_steps(s, a, b, 0.002);
    for (int j = 0; j <= n; ++j)
      ASSERT_EQ(testing::brute_force_check(s, pusher_base(), boxes, a + (b - a) * (double(j) / n)), "");
  }
  EXPECT_GE(valid, 6);
}

}  // namespace
}  // namespace jenga::planners
