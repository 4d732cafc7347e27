#include "planners/motion_validator.h"

#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "bench/planning_problems.h"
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

// the hierarchical check answers exactly as the discrete one (motion_validator.h)
// on thousands of segments of the game problems' worlds (tower, table, the
// other arm): random ones, ones through the problems' start-goal lines, and
// near-contact ones, cut by bisection where the discrete answer flips, so the
// valid side ends within a hair of an obstacle
TEST(MotionValidator, HierarchicalAnswersExactlyAsTheDiscreteCheck) {
  const bench::GameArms arms(default_arm_model());
  const std::vector<ObstacleBox> boxes = scene_boxes();
  const std::vector<bench::Problem> problems = bench::game_problems(arms, boxes, 0.001);
  ASSERT_GE(problems.size(), 20u);
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int answers[2] = {0, 0}, near_contact = 0;
  uint64_t checks[2] = {0, 0};  // discrete, hierarchical: over the valid segments
  for (const bench::Problem& p : problems) {
    const CollisionWorld world = bench::problem_world(arms, boxes, p);
    const ArmChecker checker(arms.spheres(p.arm), bench::GameArms::base(p.arm), world, 0.001);
    const SphereMotionValidator discrete(checker, 0.002, MotionCheck::kDiscrete);
    const SphereMotionValidator fast(checker, 0.002, MotionCheck::kHierarchical);
    auto agree = [&](const JointVector& a, const JointVector& b) {
      const uint64_t c0 = checker.checks();
      const bool want = discrete.check_motion(a, b);
      const uint64_t c1 = checker.checks();
      const bool got = fast.check_motion(a, b);
      EXPECT_EQ(got, want) << p.name << "\n a " << a.transpose() << "\n b " << b.transpose();
      ++answers[want];
      if (want) {
        checks[0] += c1 - c0;
        checks[1] += checker.checks() - c1;
      }
      return want;
    };
    for (int k = 0; k < 60; ++k) {
      // from a point of the start-goal line (near the tower) to a random nearby point
      const JointVector a = p.start + unit(rng) * (p.goal - p.start);
      const JointVector b = a + random_q(rng, k % 2 ? 0.4 : 1.2);
      const bool ok = agree(a, b);
      agree(p.start, p.start + unit(rng) * (p.goal - p.start));
      agree(random_q(rng), random_q(rng));
      if (ok) continue;
      // near contact: bisect the end along the segment to where the answer flips
      double lo = 0.0, hi = 1.0;  // lo valid (a itself, if a is free), hi invalid
      if (!checker.is_valid(a)) continue;
      for (int it = 0; it < 30; ++it) {
        const double t = 0.5 * (lo + hi);
        (discrete.check_motion(a, a + t * (b - a)) ? lo : hi) = t;
      }
      if (lo > 0.0) {
        agree(a, a + lo * (b - a));
        agree(a, a + hi * (b - a));
        ++near_contact;
      }
    }
  }
  // both answers well represented, and many segments end within a hair of contact
  EXPECT_GT(answers[0], 500);
  EXPECT_GT(answers[1], 500);
  EXPECT_GT(near_contact, 200);
  // the point of it: far fewer collision queries on the valid segments
  EXPECT_LT(checks[1], checks[0] / 2);
  std::cout << "segments invalid " << answers[0] << " valid " << answers[1] << " near contact " << near_contact
            << "; queries on valid ones: discrete " << checks[0] << " hierarchical " << checks[1] << "\n";
}

// with no growth the swept test is the configuration check (inside the limits)
TEST(MotionValidator, GrownCheckWithoutGrowthIsTheConfigurationCheck) {
  const bench::GameArms arms(default_arm_model());
  const CollisionWorld world(scene_boxes(), {});
  const ArmChecker checker(arms.pusher, pusher_base(), world, 0.001);
  std::mt19937_64 rng(5);
  int valid = 0;
  for (int k = 0; k < 2000; ++k) {
    const JointVector q = random_q(rng);
    const bool v = checker.is_valid(q);
    EXPECT_EQ(checker.is_free_grown(q, ArmChecker::Growth{}), v);
    valid += v;
  }
  EXPECT_GT(valid, 200);
  EXPECT_LT(valid, 1900);
}

}  // namespace
}  // namespace jenga::planners
