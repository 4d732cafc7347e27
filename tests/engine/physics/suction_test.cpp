// The stacker's suction cup: grip, carry, place, release, and overload.
#include <gtest/gtest.h>

#include <iostream>

#include "engine/physics/world.h"
#include "robots/model_io.h"
#include "tests/engine/physics/arm_driver.h"

namespace jenga {
namespace {

using testing::ArmDriver;
using testing::tool_pose_W;

// issue 3: the placed block lies within 1 mm of the commanded pose
constexpr double kPlaceTolerance = 1e-3;  // m
// and the tower stands: no tower block moves more than this
constexpr double kTowerStill = 1e-3;  // m
// the cup's sphere reaches 2.5 mm below the tool frame: 2 mm above the face
// presses it on by half a millimetre
constexpr double kCupAboveFace = 0.002;  // m
// the carry must cover at least 0.3 m (issue 3)
constexpr double kCarryDistance = 0.3;  // m

BlockPose block_on_table(const TowerDef& t, const Eigen::Vector3d& p) {
  BlockPose b;
  b.size = {t.length, t.width, t.height};
  b.X_WB.translation() = p + Eigen::Vector3d(0, 0, 0.5 * t.height);
  return b;
}

TEST(Suction, CarriesABlockFromTheTableOntoTheTower) {
  const SceneDef scene = default_scene_def();
  const TowerDef tower = scene.tower;
  // on the stacker's side of the table, 0.35 m from the tower: the arm's
  // links stay clear of the tower on the way there and back
  World world(default_arm_model(), scene, tower, {block_on_table(tower, {0.0, 0.35, 0.0})});
  const BlockId loose{static_cast<uint32_t>(tower.levels * 3)};
  const auto start = world.blocks();
  const BlockState b0 = world.block(loose);
  // cup down, its x axis at -45 degrees: the yaw at which the stacker
  // reaches over the top of an 18-level tower (at 0 degrees it does not)
  const Eigen::Vector3d down(0, 0, -1), x(1, -1, 0);
  const Eigen::Vector3d top_face = b0.X_WB.translation() + Eigen::Vector3d(0, 0, 0.5 * b0.size.z());

  ArmDriver d(world, ArmId::kStacker);
  ASSERT_TRUE(d.line_to(tool_pose_W(top_face + Eigen::Vector3d(0, 0, 0.06), down, x), 1.0));
  ASSERT_TRUE(
      d.line_to(tool_pose_W(top_face + Eigen::Vector3d(0, 0, kCupAboveFace), down, x), 0.5));
  world.set_suction(ArmId::kStacker, true);
  d.hold(0.1);
  ASSERT_TRUE(world.held_block(ArmId::kStacker));
  EXPECT_EQ(world.held_block(ArmId::kStacker)->index, loose.index);
  // the block in the tool frame, as gripped
  const Eigen::Isometry3d X_TB =
      world.tool_pose(ArmId::kStacker).inverse() * world.block(loose).X_WB;

  // the target: slot 1 of a new level 18 on top of the settled tower
  double top = 0.0;
  for (const BlockState& s : start)
    if (s.id.index < loose.index) top = std::max(top, s.X_WB.translation().z() + 0.5 * s.size.z());
  Eigen::Isometry3d X_W_target = Eigen::Isometry3d::Identity();  // even level: along x
  X_W_target.translation() << scene.pedestal_center.x(), scene.pedestal_center.y(),
      top + 0.5 * b0.size.z();
  const Eigen::Isometry3d X_WT_place = X_W_target * X_TB.inverse();

  Eigen::Isometry3d lift = world.tool_pose(ArmId::kStacker);
  lift.linear() = tool_pose_W({0, 0, 0}, down, x).linear();
  lift.translation().z() += 0.12;
  Eigen::Isometry3d above = X_WT_place;
  above.translation().z() += 0.05;
  const double carried = (above.translation() - lift.translation()).norm();
  EXPECT_GT(carried + 0.17, kCarryDistance);
  ASSERT_TRUE(d.line_to(lift, 0.5));
  // at UR3 speed, in joint space (the straight line changes IK branch): the
  // joints' peak rate is 1.5 x their travel / 0.8 s
  ASSERT_TRUE(d.joint_to(above, 0.8));
  ASSERT_TRUE(world.held_block(ArmId::kStacker)) << "dropped on the way";
  ASSERT_TRUE(d.line_to(X_WT_place, 0.6));
  d.hold(0.2);
  world.set_suction(ArmId::kStacker, false);
  EXPECT_FALSE(world.held_block(ArmId::kStacker));
  d.hold(0.2);
  Eigen::Isometry3d away = X_WT_place;
  away.translation().z() += 0.06;
  ASSERT_TRUE(d.line_to(away, 0.4));
  d.hold(0.5);

  const BlockState placed = world.block(loose);
  const double error = (placed.X_WB.translation() - X_W_target.translation()).norm();
  double tower_moved = 0.0;
  for (const BlockState& s : world.blocks())
    if (s.id.index < loose.index)
      tower_moved = std::max(tower_moved,
                             (s.X_WB.translation() - start[s.id.index].X_WB.translation()).norm());
  std::cout << "carry: " << carried + 0.12 << " m travelled, place error " << error * 1e3
            << " mm, tower moved " << tower_moved * 1e3
            << " mm, grip force at the end of the carry " << world.grip_force(ArmId::kStacker)
            << " N\n";
  EXPECT_LT(error, kPlaceTolerance);
  EXPECT_LT(tower_moved, kTowerStill);
  ASSERT_GE(world.suction_log().size(), 2u);
  EXPECT_EQ(world.suction_log().back().event, SuctionEvent::kReleased);
}

TEST(Suction, AnOverloadedGripDropsTheBlock) {
  SceneDef scene = default_scene_def();
  scene.suction.hold_force = 0.05;  // N, below the block's weight (0.16 N)
  TowerDef tower;
  tower.levels = 0;
  World world(default_arm_model(), scene, tower, {block_on_table(tower, {0.0, 0.35, 0.0})});
  const BlockState b0 = world.block(BlockId{0});
  const Eigen::Vector3d top_face = b0.X_WB.translation() + Eigen::Vector3d(0, 0, 0.5 * b0.size.z());
  ArmDriver d(world, ArmId::kStacker);
  const Eigen::Vector3d down(0, 0, -1), x(1, 0, 0);
  ASSERT_TRUE(d.line_to(tool_pose_W(top_face + Eigen::Vector3d(0, 0, 0.05), down, x), 1.0));
  ASSERT_TRUE(
      d.line_to(tool_pose_W(top_face + Eigen::Vector3d(0, 0, kCupAboveFace), down, x), 0.5));
  world.set_suction(ArmId::kStacker, true);
  d.hold(0.05);
  ASSERT_TRUE(d.line_to(tool_pose_W(top_face + Eigen::Vector3d(0, 0, 0.08), down, x), 0.5));
  EXPECT_FALSE(world.held_block(ArmId::kStacker));
  bool dropped = false;
  for (const SuctionLog& e : world.suction_log()) dropped |= e.event == SuctionEvent::kDropped;
  EXPECT_TRUE(dropped);
  // the block is back on the table
  d.hold(0.5);
  EXPECT_LT(world.block(BlockId{0}).X_WB.translation().z(), b0.X_WB.translation().z() + 0.001);
}

TEST(Suction, OnlyTheCupSucks) {
  TowerDef tower;
  tower.levels = 1;
  World world(default_arm_model(), default_scene_def(), tower);
  EXPECT_THROW(world.set_suction(ArmId::kPusher, true), std::invalid_argument);
  world.set_suction(ArmId::kStacker, true);  // nothing under the cup: no grip
  world.step(10);
  EXPECT_FALSE(world.held_block(ArmId::kStacker));
}

}  // namespace
}  // namespace jenga
