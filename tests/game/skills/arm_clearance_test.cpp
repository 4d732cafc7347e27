// The collision model the skills plan with catches an arm lying against the
// tower (issue 17, the stacker's forearm against the upper levels): for
// seeded configurations of the stacker in which a link's capsule (the
// geometry physics collides, not the planner's spheres) reaches into a tower
// block, the planner's check of the tower as physics has it reports a block.
#include <gtest/gtest.h>

#include <random>

#include "game/planning_scene.h"
#include "planners/arm_checker.h"
#include "planners/collision_world.h"
#include "tests/game/skills/skill_world.h"

namespace jenga::game {
namespace {

using testing::SkillWorld;

// the distance from p to the box (0 inside)
double box_distance(const planners::ObstacleBox& box, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p = box.X_WO.inverse() * p_W;
  const Eigen::Vector3d d = (p.cwiseAbs() - box.half_extents).cwiseMax(0.0);
  return d.norm();
}

TEST(ArmClearance, ALinkReachingIntoTheTowerIsCaughtByThePlannersCheck) {
  SkillWorld w;
  const ArmId arm = ArmId::kStacker;
  const planners::ArmSpheres& spheres = w.stacker_spheres;
  const WorldSnapshot snap = w.world.snapshot();
  std::vector<planners::ObstacleBox> blocks;
  for (const planners::ObstacleBox& b : obstacle_boxes(w.scene, snap, {}))
    if (b.id >= 0) blocks.push_back(b);
  ASSERT_EQ(blocks.size(), 24u);
  const planners::CollisionWorld scene(obstacle_boxes(w.scene, snap, {}), {});
  const Eigen::Isometry3d X_WB = w.world.base_pose(arm);
  const planners::ArmChecker checker(spheres, X_WB, scene, 0.0);
  std::mt19937_64 rng(20261220);
  int into_tower = 0, caught = 0;
  for (int n = 0; n < 20000 && into_tower < 40; ++n) {
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) {
      const JointLimits& l = w.model.limits[static_cast<size_t>(i)];
      q[i] = std::uniform_real_distribution<double>(std::max(l.lower, -3.2), std::min(l.upper, 3.2))(rng);
    }
    const planners::BodyFrames f = planners::body_frames(spheres, X_WB, q);
    // a link (not the tool) whose capsule reaches 1 mm or more into a block
    bool deep = false;
    for (int b = 2; b < planners::kToolBody && !deep; ++b) {
      const planners::Body& body = spheres.bodies[static_cast<size_t>(b)];
      for (int c = body.cap_first; c < body.cap_first + body.cap_count && !deep; ++c) {
        const Capsule& cap = spheres.capsules[static_cast<size_t>(c)];
        const Eigen::Vector3d a = f.apply(body.joints, cap.a), e = f.apply(body.joints, cap.b);
        for (int k = 0; k <= 200 && !deep; ++k) {
          const Eigen::Vector3d p = a + (e - a) * (k / 200.0);
          for (const planners::ObstacleBox& box : blocks)
            if (box_distance(box, p) < cap.radius - 0.001) deep = true;
        }
      }
    }
    if (!deep) continue;
    ++into_tower;
    const planners::CollisionReport rep = checker.first_collision(q);
    if (rep.collision()) ++caught;
    else ADD_FAILURE() << "a link reaches into the tower at q = " << q.transpose() << " and the check missed it";
  }
  EXPECT_GE(into_tower, 20) << "too few configurations against the tower to judge";
  EXPECT_EQ(caught, into_tower);
}

}  // namespace
}  // namespace jenga::game
