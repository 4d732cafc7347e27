#include "planners/collision_world.h"

#include <gtest/gtest.h>

#include <random>

#include "fine_check.h"
#include "planners/scene_boxes.h"
#include "robots/model_io.h"

namespace jenga::planners {
namespace {

// the tree's answer and the brute force agree exactly except for spheres
// within rounding of a face; none of the random spheres is that close
TEST(CollisionWorld, TreeAgreesWithBruteForceOnTheGameScene) {
  const std::vector<ObstacleBox> boxes = scene_boxes();
  const CollisionWorld world(boxes, {});
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> x(-0.15, 0.15), z(-0.05, 0.4), r(0.001, 0.05);
  int hits = 0;
  for (int k = 0; k < 20000; ++k) {
    const Ball b{{x(rng), x(rng), z(rng)}, r(rng)};
    bool brute = false;
    for (const ObstacleBox& box : boxes) brute |= testing::ball_in_box(b, box);
    const int hit = world.first_box_hit(b.c, b.r);
    ASSERT_EQ(brute, hit >= 0) << b.c.transpose() << " r " << b.r;
    if (hit >= 0) {
      EXPECT_TRUE(testing::ball_in_box(b, boxes[hit]));
      ++hits;
    }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_LT(hits, 19000);
}

TEST(CollisionWorld, OrientedBoxes) {
  // a box turned 45 deg about z: a sphere near its AABB corner but outside the box is free
  const ObstacleBox b = make_box({0, 0, 0}, {0.2, 0.02, 0.02}, M_PI / 4, 7, "rod");
  const CollisionWorld world({b}, {});
  EXPECT_EQ(world.first_box_hit({0.07, 0.07, 0}, 0.005), 0);
  EXPECT_EQ(world.first_box_hit({0.07, -0.07, 0}, 0.005), -1);
  EXPECT_EQ(world.first_box_hit({0.0, 0.0, 0.02}, 0.011), 0);
  EXPECT_EQ(world.first_box_hit({0.0, 0.0, 0.02}, 0.009), -1);
}

TEST(CollisionWorld, EmptyWorldTouchesNothing) {
  const CollisionWorld world;
  EXPECT_EQ(world.first_box_hit({0, 0, 0}, 1.0), -1);
  EXPECT_FALSE(world.may_touch_arm({0, 0, 0}, 1.0));
}

TEST(CollisionWorld, OtherArmSpheres) {
  const ArmModel& model = default_arm_model();
  const ArmSpheres s = build_arm_spheres(model, "suction");
  ObstacleArm other{&s, stacker_base(), JointVector::Zero(), "stacker"};
  const CollisionWorld world({}, {other});
  const std::vector<Ball> w = world_balls(s, other.X_WB, other.q);
  // a point at one of its sphere centres hits; far away does not
  const auto hit = world.first_arm_hit(w[s.bodies[3].first].c, 0.001);
  EXPECT_EQ(hit[0], 0);
  EXPECT_GE(hit[1], 2);  // the forearm, or the upper arm whose sphere overlaps it
  EXPECT_EQ(world.first_arm_hit({-1, -1, 0.3}, 0.01)[0], -1);
  EXPECT_TRUE(world.may_touch_arm(w[0].c, 0.01));
}

}  // namespace
}  // namespace jenga::planners
