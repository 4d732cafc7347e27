#include "game/skills/take.h"

#include <gtest/gtest.h>

#include "game/game.h"
#include "robots/model_io.h"

namespace jenga::game {
namespace {

struct Fixture {
  Game game{default_arm_model(), default_scene_def(), [] {
              GameOptions o;
              o.levels = 8;
              o.seed = 3;
              return o;
            }()};
  TurnDef def;
  uint32_t block = 3 * 3 + 1;  // level 3, middle
  BlockState b = game.world().block(BlockId{block});
  // along the block's long axis, toward the stacker (as the turn pushes)
  Eigen::Vector3d dir = [this] {
    Eigen::Vector3d axis = b.X_WB.linear().col(0);
    axis.z() = 0;
    axis.normalize();
    const Eigen::Vector3d across = game.world().base_pose(ArmId::kStacker).translation() -
                                   game.world().base_pose(ArmId::kPusher).translation();
    return axis.dot(across) < 0 ? Eigen::Vector3d(-axis) : axis;
  }();
  Eigen::Isometry3d pushed(double by) const {
    Eigen::Isometry3d X = b.X_WB;
    X.translation() += dir * by;
    return X;
  }
};

TEST(Take, ABlockInItsPlaceIsNotOutEnoughForTheCup) {
  Fixture f;
  const TakePlan t = plan_take(f.game.world(), f.game.rules(), f.def, f.dir, f.b.X_WB, f.b.size);
  EXPECT_LT(t.cup_out, 0.0);
  EXPECT_NEAR(t.end_out, 0.0, 0.002);  // flush with the footprint, to the block tolerances
}

TEST(Take, APushedOutBlockIsGrippedOnItsEndAndPulledClear) {
  Fixture f;
  const Eigen::Isometry3d X_WB = f.pushed(f.def.push_depth);
  const TakePlan t = plan_take(f.game.world(), f.game.rules(), f.def, f.dir, X_WB, f.b.size);
  EXPECT_NEAR(t.end_out, f.def.push_depth, 0.002);
  EXPECT_GT(t.cup_out, 0.0);
  // the grip: on the top face, grip_inset in from the end, the cup facing down
  const Eigen::Vector3d end = X_WB.translation() + f.dir * (0.5 * f.b.size.x());
  const Eigen::Vector3d grip = t.grip_X_WT.translation();
  EXPECT_NEAR((end - grip).dot(f.dir), f.def.grip_inset, 1e-9);
  EXPECT_NEAR(grip.z() - X_WB.translation().z(), 0.5 * f.b.size.z() + f.def.standoff, 1e-9);
  EXPECT_NEAR(t.grip_X_WT.linear().col(2).z(), -1.0, 1e-9);
  // every roll of the cup, those from which the next slot is reachable first
  ASSERT_EQ(t.goals.size(), 8u);
  ASSERT_EQ(t.tiers.size(), t.goals.size());
  EXPECT_EQ(t.tiers.front(), 0) << "no cup roll reaches the next slot";
  for (size_t i = 1; i < t.tiers.size(); ++i) EXPECT_GE(t.tiers[i], t.tiers[i - 1]);
  for (const Eigen::Isometry3d& g : t.goals) {
    const Eigen::Vector3d d = g.translation() - grip;
    EXPECT_NEAR(d.z(), f.def.hover, 1e-9);
    EXPECT_NEAR(d.dot(f.dir), f.def.approach_out, 1e-9);
  }
  // the lines: down onto the end, out along the axis until clear, up
  ASSERT_EQ(t.lines.size(), 3u);
  EXPECT_NEAR((t.goals[0].translation() + t.lines[0] - grip).norm(), 0.0, 1e-9);
  const double pull = t.lines[1].dot(f.dir);
  EXPECT_NEAR(pull, pull_length(f.game.world(), f.def, f.dir, X_WB, f.b.size.x()), 1e-12);
  EXPECT_GT(pull, 0.05);
  EXPECT_NEAR(pull_length(f.game.world(), f.def, f.dir, f.pushed(f.def.push_depth + pull), f.b.size.x()), 0.0, 1e-9);
  EXPECT_NEAR(t.lines[2].z(), f.def.hover + f.def.lift_extra, 1e-12);
}

TEST(Take, TheApproachGoesOnlyToRollsThatCanPlaceWhenThereAreAny) {
  TakePlan t;
  for (int k = 0; k < 4; ++k) t.goals.push_back(Eigen::Isometry3d(Eigen::Translation3d(0.01 * k, 0, 0)));
  t.tiers = {0, 0, 1, 1};
  std::vector<Eigen::Isometry3d> goals = approach_goals(t);
  ASSERT_EQ(goals.size(), 2u);
  EXPECT_DOUBLE_EQ(goals[0].translation().x(), 0.0);
  EXPECT_DOUBLE_EQ(goals[1].translation().x(), 0.01);
  // none can place: every roll, in order (a take that may still work out)
  t.tiers = {1, 1, 1, 1};
  goals = approach_goals(t);
  ASSERT_EQ(goals.size(), 4u);
  for (size_t k = 0; k < goals.size(); ++k) EXPECT_DOUBLE_EQ(goals[k].translation().x(), 0.01 * static_cast<double>(k));
}

}  // namespace
}  // namespace jenga::game
