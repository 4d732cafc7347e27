// The tower watch and the placement checks of issue 17: a tower left alone
// is still, a block the stick pushes is the one the watch finds moved, a
// placement goes beside its neighbour where that neighbour actually lies,
// and a placed block that slid is told from one that did not.
#include "game/skills/tower_watch.h"

#include <gtest/gtest.h>

#include <numbers>

#include "game/skills/place.h"
#include "game/skills/push.h"
#include "game/skills/skill_planner.h"
#include "tests/game/skills/skill_world.h"

namespace jenga::game {
namespace {

using testing::SkillWorld;

TEST(TowerWatch, ATowerLeftAloneHoldsStill) {
  SkillWorld w;
  TowerWatch watch;
  EXPECT_FALSE(watch.armed());
  watch.arm(w.world, {});
  ASSERT_TRUE(watch.armed());
  w.world.step(250);  // 0.5 s
  const Disturbance d = watch.worst(w.world);
  EXPECT_LT(d.moved, 0.0005) << "block " << d.block;
  EXPECT_LT(d.tilt, 0.01);
  EXPECT_FALSE(TowerWatch::too_much(d));
}

TEST(TowerWatch, TheBlockTheStickPushesIsFoundMovedAndTheOnesIgnoredAreNot) {
  SkillWorld w;
  SkillPlanner planner(w.world, w.pusher_spheres, w.stacker_spheres, w.def, 7);
  const uint32_t block = SkillWorld::middle(3);
  const BlockState b = w.world.block(BlockId{block});
  const PushLine line = tower_push_line(w.world, w.def, b);
  // the watch keeps every block, the pushed one too; a second ignores it
  TowerWatch all, others;
  all.arm(w.world, {});
  others.arm(w.world, {block});
  PushSkill push(w.world, planner, w.def, block, line, blocks_in_levels(w.rules, 2, 4, block),
                 tight_threshold(w.def, w.rules.top_level(), 3));
  ASSERT_FALSE(push.approach());
  const auto steps = static_cast<int>(20.0 / w.world.dt());
  for (int i = 0; i < steps && !planner.motion_done(ArmId::kPusher); ++i) {
    planner.before_step();
    w.world.step();
  }
  ASSERT_FALSE(push.probe());
  for (int i = 0; i < steps && !planner.motion_done(ArmId::kPusher); ++i) {
    planner.before_step();
    w.world.step();
  }
  const Disturbance d = all.worst(w.world);
  EXPECT_EQ(d.block, block);
  EXPECT_GT(d.moved, 0.5 * w.def.tight_window);
  EXPECT_TRUE(TowerWatch::too_much(d));
  const Disturbance o = others.worst(w.world);
  EXPECT_NE(o.block, block);
  EXPECT_LT(o.moved, d.moved);
  // the blocks that came along (the put-back may touch them): the pushed
  // one for the watch that keeps it, and only those that moved that far
  const std::set<uint32_t> moved = all.moved_more_than(w.world, 0.5 * d.moved);
  EXPECT_TRUE(moved.count(block));
  EXPECT_FALSE(others.moved_more_than(w.world, 0.5 * d.moved).count(block));
  EXPECT_TRUE(others.moved_more_than(w.world, o.moved).empty());
  if (o.moved > 0.0) {
    EXPECT_TRUE(others.moved_more_than(w.world, 0.99 * o.moved).count(o.block));
  }
}

TEST(TowerWatch, LimitsJudgeMovedAndTiltEachAgainstItsOwn) {
  const WatchLimits limits{0.004, 0.05};
  EXPECT_FALSE(TowerWatch::too_much({1, 0.0039, 0.0}, limits));
  EXPECT_TRUE(TowerWatch::too_much({1, 0.0041, 0.0}, limits));
  EXPECT_TRUE(TowerWatch::too_much({1, 0.0, 0.06}, limits));
  EXPECT_FALSE(TowerWatch::too_much({1, 0.003, 0.04}, limits));
}

TEST(Placement, TheBlockGoesOnTheLevelBelowAsItLiesAndBesideItsNeighbour) {
  SkillWorld w;
  const int top = w.rules.top_level();  // 7, complete
  const Eigen::Vector3d size(w.tower.length, w.tower.width, w.tower.height);
  // on a new level: on the top faces of the level below, over its middle block
  const Eigen::Isometry3d X_new = placement_pose(w.world, w.rules, {top + 1, 1}, size, 0.001);
  double top_z = -1.0;
  for (int s = 0; s < 3; ++s) {
    const BlockState b = w.world.block(BlockId{*w.rules.block_at({top, s})});
    top_z = std::max(top_z, b.X_WB.translation().z() + 0.5 * b.size.z());
  }
  EXPECT_NEAR(X_new.translation().z(), top_z + 0.5 * size.z(), 1e-9);
  const BlockState mid = w.world.block(BlockId{*w.rules.block_at({top, 1})});
  const Eigen::Vector3d along = X_new.linear().col(0);
  // square to the level below: its long axis across theirs
  EXPECT_NEAR(std::abs(along.dot(mid.X_WB.linear().col(0))), 0.0, 0.02);
  // the top level with its edge block taken: the edge goes back beside the
  // middle block where that block lies, one width and the gaps away
  TowerRules books = w.rules;
  const uint32_t edge = *books.block_at({top, 0});
  books.take(edge);
  const Eigen::Isometry3d X_edge = placement_pose(w.world, books, {top, 0}, size, 0.001);
  const BlockState m = w.world.block(BlockId{*books.block_at({top, 1})});
  const Eigen::Vector3d d = X_edge.translation() - m.X_WB.translation();
  const double side_gap = std::abs(d.dot(m.X_WB.linear().col(1))) - 0.5 * (m.size.y() + size.y());
  EXPECT_NEAR(side_gap, w.tower.lateral_gap + 0.001, 2e-5);
  // and on the same side as its nominal slot
  const Eigen::Vector3d nominal = w.rules.slot_pose({top, 0}).translation() - m.X_WB.translation();
  EXPECT_GT(d.dot(nominal), 0.0);
}

TEST(Placement, ABlockThatSlidOrTurnedIsToldFromOneThatLiesWhereItWasPut) {
  Eigen::Isometry3d put = Eigen::Isometry3d::Identity();
  put.translation() = Eigen::Vector3d(0.01, 0.0, 0.3);
  PlacementError e = placement_error(put, put);
  EXPECT_NEAR(e.lateral, 0.0, 1e-12);
  EXPECT_NEAR(e.vertical, 0.0, 1e-12);
  EXPECT_NEAR(e.yaw, 0.0, 1e-6);
  Eigen::Isometry3d slid = put;
  slid.translation() += Eigen::Vector3d(0.003, 0.004, -0.001);
  slid.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  e = placement_error(put, slid);
  EXPECT_NEAR(e.lateral, 0.005, 1e-9);
  EXPECT_NEAR(e.vertical, -0.001, 1e-9);
  EXPECT_NEAR(e.yaw, 0.1, 1e-6);
  // end for end is the same block in the same slot
  Eigen::Isometry3d turned = put;
  turned.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(placement_error(put, turned).yaw, 0.0, 1e-6);
}

}  // namespace
}  // namespace jenga::game
