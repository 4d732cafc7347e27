// Ray picking on the blocks' collision boxes.
#include <gtest/gtest.h>

#include "engine/physics/world.h"
#include "robots/model_io.h"

namespace jenga {
namespace {

// the slab test is exact, but settled blocks tilt by a few urad and lean by
// fractions of a mm against the nominal geometry the test expects
constexpr double kHitTolerance = 1e-5;  // m
constexpr double kNormalTolerance = 1e-6;

class RayPick : public ::testing::Test {
 protected:
  RayPick()
      : world_(default_arm_model(), default_scene_def(), [] {
          TowerDef t;
          t.levels = 6;
          return t;
        }()) {}
  World world_;
};

TEST_F(RayPick, EveryBlockIsHitAtItsSideCentre) {
  for (const BlockState& b : world_.blocks()) {
    // from outside the tower along the block's width axis (y of the block)
    const Eigen::Vector3d side = b.X_WB.linear().col(1);
    const Eigen::Vector3d centre = b.X_WB.translation();
    // the middle block of a level is hidden by an edge block from the side:
    // come from above for it instead, when it is the top level
    if (b.id.index % 3 == 1) continue;
    // from the tower's outside: the side the slot is offset to
    const double sign =
        Eigen::Vector2d(centre.x(), centre.y()).dot(side.head<2>()) > 0.0 ? 1.0 : -1.0;
    const Eigen::Vector3d origin = centre + sign * 0.5 * side;
    const auto hit = world_.ray_pick(origin, -sign * side);
    ASSERT_TRUE(hit) << "block " << b.id.index;
    EXPECT_EQ(hit->block.index, b.id.index);
    EXPECT_NEAR(hit->distance, 0.5 - 0.5 * b.size.y(), kHitTolerance);
    EXPECT_NEAR(hit->normal_W.dot(sign * side), 1.0, kNormalTolerance);
  }
}

TEST_F(RayPick, FromAboveHitsTheTopLevel) {
  const auto hit = world_.ray_pick({0.0, 0.0, 1.0}, {0.0, 0.0, -1.0});
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->block.index, 16u);  // level 5, slot 1
  const BlockState top = world_.block(hit->block);
  EXPECT_NEAR(hit->p_W.z(), top.X_WB.translation().z() + 0.5 * top.size.z(), kHitTolerance);
}

TEST_F(RayPick, MissesAndBadRays) {
  EXPECT_FALSE(world_.ray_pick({0.5, 0.3, 1.0}, {0.0, 0.0, -1.0}));  // beside the tower
  EXPECT_FALSE(world_.ray_pick({0.0, 0.0, 1.0}, {0.0, 0.0, 1.0}));   // pointing away
  EXPECT_THROW(world_.ray_pick({0, 0, 1}, {0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(world_.ray_pick({0, 0, std::nan("")}, {0, 0, -1}), std::invalid_argument);
}

}  // namespace
}  // namespace jenga
