#include "game/skills/take.h"

#include <gtest/gtest.h>

#include "game/game.h"
#include "game/skills/skill_planner.h"
#include "robots/ik.h"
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

// Near the top of the stacker's reach a roll of the cup may place the block
// with the grip exactly as planned and not with the block a degree turned in
// the cup (seed 15831, turn 25: "cannot carry the block over the tower: no IK
// solution reaches it"). With place_check_margin a roll counts as placing
// only if it still does with the block turned 2 degrees or shifted 2 mm in
// the cup: on towers up to the scene's highest, for blocks pushed out
// straight or turned a little, those rolls are a subset of the exact
// check's and every one of them has a non-singular solution for each such
// block pose (the game case is Turn.ARollThatCanPlaceOnlyWithTheGripExactlyAsPlannedIsNotTaken)
TEST(Take, ARollCountsAsPlacingOnlyWithAMarginForHowTheBlockLiesInTheCup) {
  int checked = 0;
  for (const int levels : {19, 21, 23}) {
    const Game game{default_arm_model(), default_scene_def(), [&] {
                      GameOptions o;
                      o.levels = levels;
                      o.seed = 11;
                      return o;
                    }()};
    const World& world = game.world();
    TurnDef exact;
    exact.place_check_margin = false;
    const TurnDef margin;
    const AnalyticIk ik(world.model());
    const Eigen::Isometry3d X_BW = world.base_pose(ArmId::kStacker).inverse();
    const Eigen::Isometry3d X_FT = world.model().tool(world.scene().arms[arm_index(ArmId::kStacker)].tool).X_FT;
    const Eigen::Isometry3d X_slot = game.rules().slot_pose(game.rules().next_placement());
    for (int level = 2; level < levels - 3; level += 2) {
      const BlockState b = world.block(BlockId{static_cast<uint32_t>(3 * level + 1)});
      Eigen::Vector3d dir = b.X_WB.linear().col(0);
      dir.z() = 0;
      dir.normalize();
      const Eigen::Vector3d across = world.base_pose(ArmId::kStacker).translation() - world.base_pose(ArmId::kPusher).translation();
      if (dir.dot(across) < 0) dir = -dir;
      for (const double yaw : {-0.04, 0.0, 0.04}) {  // rad: as a push may leave it turned
      Eigen::Isometry3d X_WB = b.X_WB;
      X_WB.translation() += dir * margin.push_depth;
      X_WB.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * X_WB.linear();
      const TakePlan with = plan_take(world, game.rules(), margin, dir, X_WB, b.size);
      const TakePlan without = plan_take(world, game.rules(), exact, dir, X_WB, b.size);
      // the goals are the same rolls, each in its tier
      auto tier_of = [](const TakePlan& t, const Eigen::Isometry3d& g) {
        for (size_t i = 0; i < t.goals.size(); ++i)
          if (t.goals[i].isApprox(g, 1e-12)) return t.tiers[i];
        return -1;
      };
      for (size_t i = 0; i < with.goals.size(); ++i) {
        const int exact_tier = tier_of(without, with.goals[i]);
        ASSERT_GE(exact_tier, 0);
        // the exact check has two tiers: it places (0) or not (2)
        EXPECT_TRUE(exact_tier == 0 || exact_tier == 2) << exact_tier;
        // a roll the margin leaves out but the exact check keeps is tier 1
        EXPECT_EQ(with.tiers[i] == 1, exact_tier == 0 && with.tiers[i] != 0) << "levels " << levels;
        if (with.tiers[i] != 0) continue;
        EXPECT_EQ(exact_tier, 0) << "levels " << levels << ", block of level " << level;
        const Eigen::Vector3d approach = Eigen::Vector3d::UnitZ() * margin.hover + dir * margin.approach_out;
        const Eigen::Isometry3d X_TB = translated(with.goals[i], -approach).inverse() * X_WB;
        const double two_degrees = 2.0 * M_PI / 180.0;
        for (const Eigen::Isometry3d& lies :
             {Eigen::Isometry3d(Eigen::AngleAxisd(two_degrees, Eigen::Vector3d::UnitZ())),
              Eigen::Isometry3d(Eigen::AngleAxisd(-two_degrees, Eigen::Vector3d::UnitZ())),
              Eigen::Isometry3d(Eigen::Translation3d(0.002, 0, 0)), Eigen::Isometry3d(Eigen::Translation3d(-0.002, 0, 0))}) {
          bool found = false;
          for (const double turn : {0.0, M_PI}) {
            const Eigen::Isometry3d place =
                X_slot * Eigen::Isometry3d(Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ())) * (X_TB * lies).inverse();
            for (const IkSolution& sol :
                 ik.solve(X_BW * translated(place, Eigen::Vector3d::UnitZ() * margin.hover), X_FT).solutions)
              found = found || !sol.singular;
          }
          EXPECT_TRUE(found) << "levels " << levels << ", block of level " << level << ", roll " << i;
          ++checked;
        }
      }
      }
    }
  }
  EXPECT_GT(checked, 1000);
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
  // none with the margin: those that place with the grip as planned, before
  // those that cannot place at all
  t.tiers = {1, 2, 1, 2};
  goals = approach_goals(t);
  ASSERT_EQ(goals.size(), 2u);
  EXPECT_DOUBLE_EQ(goals[0].translation().x(), 0.0);
  EXPECT_DOUBLE_EQ(goals[1].translation().x(), 0.02);
}

}  // namespace
}  // namespace jenga::game
