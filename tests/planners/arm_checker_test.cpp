#include "planners/arm_checker.h"

#include <gtest/gtest.h>

#include <chrono>
#include <random>

#include "bench/planning_problems.h"
#include "fine_check.h"
#include "planners/scene_boxes.h"
#include "robots/model_io.h"

namespace jenga::planners {
namespace {

struct Game : bench::GameArms {
  Game() : GameArms(default_arm_model()) {}
  std::vector<ObstacleBox> boxes = scene_boxes();
  CollisionWorld world{boxes, {}};
};

TEST(ArmChecker, HomeIsFreeInTheGameScene) {
  Game g;
  const ArmChecker c(g.pusher, pusher_base(), g.world, 0.001);
  EXPECT_TRUE(c.is_valid(JointVector::Zero()));
  EXPECT_FALSE(c.first_collision(JointVector::Zero()).collision());
  EXPECT_EQ(c.checks(), 1u);
}

TEST(ArmChecker, ReportsTheFirstCollidingPair) {
  Game g;
  const ArmChecker c(g.pusher, pusher_base(), g.world, 0.001);
  // shoulder lift by 115 deg: the straight arm points below the table top
  JointVector q = JointVector::Zero();
  q[1] = 2.0;
  CollisionReport r = c.first_collision(q);
  ASSERT_TRUE(r.collision());
  EXPECT_EQ(r.kind, CollisionReport::Kind::kBox);
  EXPECT_NE(describe(r, g.model, g.world).find("table"), std::string::npos) << describe(r, g.model, g.world);

  // the wrist folded back by wrist 1: the tool meets the upper arm
  q = JointVector::Zero();
  q[2] = 2.9;
  q[3] = 2.5;
  const CollisionWorld empty;
  r = ArmChecker(g.pusher, pusher_base(), empty, 0.001).first_collision(q);
  ASSERT_TRUE(r.collision());
  EXPECT_EQ(r.kind, CollisionReport::Kind::kSelf) << describe(r, g.model, empty);

  q = JointVector::Zero();
  q[4] = 7.0;
  r = c.first_collision(q);
  EXPECT_EQ(r.kind, CollisionReport::Kind::kJointLimit);
  EXPECT_EQ(r.body, 4);
  EXPECT_EQ(describe(r, g.model, g.world), "joint 5 outside its limits");
}

TEST(ArmChecker, OtherArmIsAnObstacle) {
  Game g;
  // both arms stretched horizontally along the diagonal toward each other
  // (q1 = -90 deg turns the arm toward -x_B, q2 = -90 deg lays it down); no tower
  JointVector q = JointVector::Zero();
  q[0] = -M_PI / 2;
  q[1] = -M_PI / 2;
  const CollisionWorld world({}, {{&g.stacker, stacker_base(), q, "stacker"}});
  const ArmChecker c(g.pusher, pusher_base(), world, 0.001);
  const CollisionReport r = c.first_collision(q);
  ASSERT_TRUE(r.collision());
  EXPECT_NE(describe(r, g.model, world).find("stacker"), std::string::npos) << describe(r, g.model, world);
}

// the fast check agrees with an independent brute force on random configurations
TEST(ArmChecker, AgreesWithBruteForce) {
  Game g;
  const ArmChecker c(g.pusher, pusher_base(), g.world, 0.0);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  int valid = 0;
  for (int k = 0; k < 5000; ++k) {
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
    const bool brute = testing::brute_force_check(g.pusher, pusher_base(), g.boxes, q).empty();
    ASSERT_EQ(c.is_valid(q), brute) << q.transpose();
    valid += brute;
  }
  EXPECT_GT(valid, 500);
}

// its speed is bench/planning_bench's business (no wall-clock assertions in
// tests: they fail under load); here: random configurations on the game scene
// give both answers, and the same answer twice
TEST(ArmChecker, RandomConfigurationsGiveBothAnswersRepeatably) {
  Game g;
  const ArmChecker c(g.pusher, pusher_base(), g.world, 0.001);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  int valid = 0;
  constexpr int kSamples = 2000;
  for (int n = 0; n < kSamples; ++n) {
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
    const bool v = c.is_valid(q);
    EXPECT_EQ(v, c.is_valid(q));
    valid += v;
  }
  EXPECT_GT(valid, 0);
  EXPECT_LT(valid, kSamples);
}

}  // namespace
}  // namespace jenga::planners
