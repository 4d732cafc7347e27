#include "game/skills/push.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/game/skills/skill_world.h"

namespace jenga::game {
namespace {

using testing::SkillWorld;

// pure geometry is exact to rounding
constexpr double kExact = 1e-12;
// the stick ends its lines within this of the goal: the servos track the
// trajectory to a fraction of a millimetre once it rests
constexpr double kTrack = 0.002;  // m
// a push and each of its moves take a few seconds simulated; past this one is stuck
constexpr double kMoveLimit = 20.0;  // s

Eigen::Isometry3d block_at(double yaw, const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = p;
  return X;
}

const Eigen::Vector3d kSize(0.075, 0.025, 0.015);
const Eigen::Vector3d kPusher(-0.2, -0.2, 0.0), kStacker(0.2, 0.2, 0.0);

TEST(Push, TheLineRunsAlongTheBlockAwayFromThePusher) {
  for (double yaw : {0.0, 0.5 * std::numbers::pi, std::numbers::pi, -0.5 * std::numbers::pi, 0.3}) {
    const Eigen::Isometry3d X_WB = block_at(yaw, Eigen::Vector3d(0.01, -0.02, 0.3));
    const PushLine line = push_line(X_WB, kSize, kPusher, kStacker);
    EXPECT_NEAR(line.dir_W.norm(), 1.0, kExact);
    EXPECT_NEAR(line.dir_W.z(), 0.0, kExact);
    EXPECT_NEAR(std::abs(line.dir_W.dot(X_WB.linear().col(0))), 1.0, kExact) << "along the long axis";
    EXPECT_GE(line.dir_W.dot(kStacker - kPusher), 0.0) << "toward the stacker";
    // the contact is the centre of the end face the pusher meets
    EXPECT_NEAR((line.block_W - line.contact_W).dot(line.dir_W), 0.5 * kSize.x(), kExact);
    EXPECT_NEAR((line.block_W - line.contact_W).cross(line.dir_W).norm(), 0.0, kExact);
  }
}

TEST(Push, ThePrePushPoseLiesOnTheAxisAtTheClearanceFacingTheBlock) {
  const PushLine line = push_line(block_at(0.3, Eigen::Vector3d(0, 0, 0.2)), kSize, kPusher, kStacker);
  for (double clearance : {0.0, 0.02, 0.05}) {
    const Eigen::Isometry3d X = pre_push_pose(line, clearance);
    const Eigen::Vector3d d = X.translation() - line.contact_W;
    EXPECT_NEAR(d.dot(line.dir_W), -clearance, kExact);
    EXPECT_NEAR(d.cross(line.dir_W).norm(), 0.0, kExact) << "off the axis";
    EXPECT_NEAR((X.linear().col(2) - line.dir_W).norm(), 0.0, kExact) << "the stick points along the push";
    EXPECT_NEAR((X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, kExact);
  }
}

TEST(Push, TheFollowUpGoesInToTheDepthAndBackOut) {
  const PushLine line = push_line(block_at(1.0, Eigen::Vector3d(0, 0, 0.2)), kSize, kPusher, kStacker);
  const std::vector<Eigen::Vector3d> lines = push_follow_up(line, 0.02, 0.04);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NEAR(lines[0].dot(line.dir_W), 0.06, kExact);
  EXPECT_NEAR((lines[0] + lines[1]).norm(), 0.0, kExact);
  // from the pre-push pose the push ends `depth` past the contact
  const Eigen::Vector3d end = pre_push_pose(line, 0.02).translation() + lines[0];
  EXPECT_NEAR((end - push_to(Eigen::Isometry3d::Identity(), line, 0.04).translation()).norm(), 0.0, kExact);
}

TEST(Push, LinesKeepTheToolOrientation) {
  const PushLine line = push_line(block_at(0.0, Eigen::Vector3d(0, 0, 0.2)), kSize, kPusher, kStacker);
  const Eigen::Isometry3d X_WT = pre_push_pose(line, 0.02) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d in = push_to(X_WT, line, 0.01), out = push_back_off(X_WT, line, 0.02);
  EXPECT_TRUE(in.linear().isApprox(X_WT.linear(), kExact));
  EXPECT_TRUE(out.linear().isApprox(X_WT.linear(), kExact));
  EXPECT_NEAR((in.translation() - line.contact_W).dot(line.dir_W), 0.01, kExact);
  EXPECT_NEAR((out.translation() - pre_push_pose(line, 0.02).translation()).norm(), 0.0, kExact);
}

TEST(Push, DeeperBlocksMayResistMoreUpToTheCap) {
  TurnDef def;
  double last = 0.0;
  for (int level = 12; level >= 0; --level) {
    const double t = tight_threshold(def, 12, level);
    EXPECT_GE(t, last);
    EXPECT_LE(t, def.tight_force_max);
    last = t;
  }
  EXPECT_DOUBLE_EQ(tight_threshold(def, 12, 12), std::min(def.tight_force, def.tight_force_max));
}

TEST(Push, TheLowPassFollowsTheForceWithItsTimeConstant) {
  double f = 0.0;
  for (int i = 0; i < 1000; ++i) f = low_pass(f, 2.0, 0.002, 0.1);
  EXPECT_NEAR(f, 2.0, 1e-6);
  EXPECT_DOUBLE_EQ(low_pass(0.0, 2.0, 0.002, 0.1), 2.0 * 0.002 / 0.1);
  EXPECT_DOUBLE_EQ(low_pass(1.0, 3.0, 0.5, 0.1), 3.0) << "a step longer than tau takes the force as it is";
}

// steps the world until the pusher's motion is done (false: stuck)
bool run_motion(World& world, SkillPlanner& planner) {
  for (double t0 = world.time(); world.time() - t0 < kMoveLimit;) {
    planner.before_step();
    world.step();
    if (planner.motion_done(ArmId::kPusher)) return true;
  }
  return false;
}

// steps the world while the push is under way; what it found
PushVerdict run_push(World& world, SkillPlanner& planner, PushSkill& push, bool probing) {
  for (double t0 = world.time(); world.time() - t0 < kMoveLimit;) {
    planner.before_step();
    world.step();
    const PushVerdict v = push.watch(probing);
    if (v != PushVerdict::kUnderWay) return v;
  }
  return PushVerdict::kUnderWay;
}

struct PushFixture {
  SkillWorld w;
  SkillPlanner planner{w.world, w.pusher_spheres, w.stacker_spheres, w.def, 11};
  uint32_t block = SkillWorld::middle(3);
  BlockState b = w.world.block(BlockId{block});
  PushLine line = tower_push_line(w.world, w.def, b);
  std::set<uint32_t> skip = blocks_in_levels(w.rules, 2, 4, block);
};

TEST(Push, AMiddleBlockGivesAndIsPushedOutCleanly) {
  PushFixture f;
  PushSkill push(f.w.world, f.planner, f.w.def, f.block, f.line, f.skip,
                 tight_threshold(f.w.def, f.w.rules.top_level(), 3));
  ASSERT_FALSE(push.approach());
  ASSERT_TRUE(run_motion(f.w.world, f.planner));
  const Eigen::Vector3d at = f.w.world.tool_pose(ArmId::kPusher).translation();
  EXPECT_LT((at - pre_push_pose(f.line, f.w.def.approach_clearance).translation()).norm(), kTrack);
  ASSERT_FALSE(push.probe());
  EXPECT_EQ(run_push(f.w.world, f.planner, push, true), PushVerdict::kGave);
  ASSERT_FALSE(push.push_out());
  EXPECT_EQ(run_push(f.w.world, f.planner, push, false), PushVerdict::kDone);
  EXPECT_FALSE(push.tight());
  // the middle block slides nearly as far as the stick went (it lags a little at first)
  EXPECT_GT(push.distance(), 0.75 * f.w.def.push_depth);
  EXPECT_LT(push.distance(), f.w.def.push_depth + f.w.def.push_slide);
  EXPECT_GT(push.peak_force(), 0.0);
  EXPECT_LT(push.peak_force(), f.w.def.abort_force);
  ASSERT_FALSE(push.back_off());
  ASSERT_TRUE(run_motion(f.w.world, f.planner));
  EXPECT_LT((f.w.world.tool_pose(ArmId::kPusher).translation() -
             push_back_off(Eigen::Isometry3d::Identity(), f.line, f.w.def.approach_clearance).translation())
                .norm(),
            kTrack);
}

TEST(Push, ABlockThatResistsInTheWindowIsTight) {
  PushFixture f;
  // any touch counts as resisting
  PushSkill push(f.w.world, f.planner, f.w.def, f.block, f.line, f.skip, 1e-6);
  ASSERT_FALSE(push.approach());
  ASSERT_TRUE(run_motion(f.w.world, f.planner));
  ASSERT_FALSE(push.probe());
  EXPECT_EQ(run_push(f.w.world, f.planner, push, true), PushVerdict::kTight);
  EXPECT_TRUE(push.tight());
  EXPECT_LT(push.distance(), f.w.def.tight_window) << "judged early in the push";
}

}  // namespace
}  // namespace jenga::game
