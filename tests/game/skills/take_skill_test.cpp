#include "game/skills/take_skill.h"

#include <gtest/gtest.h>

#include "game/skills/push.h"
#include "tests/game/skills/skill_world.h"

namespace jenga::game {
namespace {

using testing::SkillWorld;

struct TakeFixture {
  SkillWorld w;
  uint32_t block = SkillWorld::middle(3);
  BlockState b = w.world.block(BlockId{block});
  PushLine line = tower_push_line(w.world, w.def, b);
  std::set<uint32_t> skip = blocks_in_levels(w.rules, 2, 4, block);

  bool can_take(const TurnDef& def) {
    SkillPlanner planner(w.world, w.pusher_spheres, w.stacker_spheres, def, 5);
    return can_take_pushed(planner, w.world, w.rules.without(block), def, block, b, line.dir_W, line.depth, skip);
  }
};

TEST(TakeSkill, APushedBlockLyingAsPlannedIsNotAstrayAndOneTurnedOrShiftedIs) {
  const Eigen::Vector3d dir(0, 1, 0);
  Eigen::Isometry3d X_WB0 = Eigen::Isometry3d::Identity();
  X_WB0.translation() << 0.01, -0.02, 0.3;
  X_WB0.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double depth = 0.031, slide = 0.005;
  auto pushed = [&](double along, double sideways, double yaw_deg) {
    Eigen::Isometry3d X = X_WB0;
    X.translation() += along * dir + sideways * Eigen::Vector3d::UnitX();
    X.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) * X.linear();
    return X;
  };
  // anywhere in the planned range, with the tolerances' jiggle
  EXPECT_FALSE(pushed_astray(X_WB0, pushed(0.031, 0.0, 0.0), dir, depth, slide));
  EXPECT_FALSE(pushed_astray(X_WB0, pushed(0.0355, 0.001, 1.5), dir, depth, slide));
  EXPECT_FALSE(pushed_astray(X_WB0, pushed(0.0295, -0.001, -1.5), dir, depth, slide));
  // turned, shifted, short or past
  EXPECT_EQ(pushed_astray(X_WB0, pushed(0.033, 0.0, 8.6), dir, depth, slide), "turned it 8.6 degrees");
  EXPECT_EQ(pushed_astray(X_WB0, pushed(0.033, -0.0032, 0.0), dir, depth, slide), "moved it 3.2 mm sideways");
  EXPECT_EQ(pushed_astray(X_WB0, pushed(0.033, 0.0032, -8.6), dir, depth, slide),
            "turned it 8.6 degrees and moved it 3.2 mm sideways");
  EXPECT_EQ(pushed_astray(X_WB0, pushed(0.045, 0.0, 0.0), dir, depth, slide),
            "left it 45.0 mm out where 31.0-36.0 mm was planned");
  EXPECT_EQ(pushed_astray(X_WB0, pushed(0.020, 0.002, 3.0), dir, depth, slide),
            "turned it 3.0 degrees, moved it 2.0 mm sideways and left it 20.0 mm out where 31.0-36.0 mm was planned");
  Eigen::Isometry3d sunk = pushed(0.033, 0.0, 0.0);
  sunk.translation().z() -= 0.004;
  EXPECT_EQ(pushed_astray(X_WB0, sunk, dir, depth, slide), "dropped it 4.0 mm");
  // a tilt counts as a turn too
  Eigen::Isometry3d tilted = pushed(0.033, 0.0, 0.0);
  tilted.linear() = Eigen::AngleAxisd(0.1, dir) * tilted.linear();
  EXPECT_TRUE(pushed_astray(X_WB0, tilted, dir, depth, slide));
}

TEST(TakeSkill, AMiddleBlockPushedOutCanBeTaken) {
  TakeFixture f;
  EXPECT_TRUE(f.can_take(f.w.def));
  // a pure query: the books are as they were
  ASSERT_TRUE(f.w.rules.slot_of(f.block).has_value());
  EXPECT_EQ(f.w.rules.slot_of(f.block)->level, 3);
  EXPECT_TRUE(f.w.rules.in_play().empty());
}

TEST(TakeSkill, APullBeyondTheStackersReachCannot) {
  TakeFixture f;
  TurnDef def = f.w.def;
  def.pull_clearance = 0.6;  // a pull far beyond the stacker's reach
  EXPECT_FALSE(f.can_take(def));
}

TEST(TakeSkill, ABlockInItsPlaceIsNotOutEnoughToApproach) {
  TakeFixture f;
  SkillPlanner planner(f.w.world, f.w.pusher_spheres, f.w.stacker_spheres, f.w.def, 5);
  TakeSkill take(f.w.world, planner, f.w.rules, f.w.def, f.block, f.line.dir_W, f.skip);
  const auto error = take.approach();
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->code, "not_out");
  EXPECT_FALSE(take.started());
  EXPECT_FALSE(planner.motion(ArmId::kStacker).active) << "nothing set off";
}

TEST(TakeSkill, WithoutSuctionTheCupHoldsNothingAndPressesOnceAfterTheTimeout) {
  TakeFixture f;
  SkillPlanner planner(f.w.world, f.w.pusher_spheres, f.w.stacker_spheres, f.w.def, 5);
  TakeSkill take(f.w.world, planner, f.w.rules, f.w.def, f.block, f.line.dir_W, f.skip);
  uint32_t held = 0;
  EXPECT_EQ(take.watch_grip(0.0, &held), GripVerdict::kWaiting);
  EXPECT_EQ(take.watch_grip(f.w.def.grip_timeout + 0.01, &held), GripVerdict::kPress);
}

}  // namespace
}  // namespace jenga::game
