#include "game/arm_motion.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "game/game.h"
#include "game/replay.h"
#include "robots/model_io.h"

namespace jenga::game {
namespace {

// the servo tracks a reference at rest to a fraction of a milliradian
constexpr double kServoTolerance = 1e-3;  // rad
constexpr uint64_t kMaxSteps = 5000;      // 10 s simulated, far more than one move takes

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("jenga_arm_motion_test_" + name + "_" + std::to_string(::getpid()) + ".jsonl"))
      .string();
}

GameOptions small_game(const std::string& record = "") {
  GameOptions o;
  o.levels = 3;
  o.seed = 5;
  o.hash_every = 50;
  o.record_path = record;
  return o;
}

// a move of the wrist joints only, clear of the tower and the table
JointVector wrist_target(const JointVector& q0) {
  JointVector q = q0;
  q[4] += 0.3;
  q[5] -= 0.8;
  return q;
}

void run_until_still(Game& g) {
  for (uint64_t i = 0; i < kMaxSteps && g.moving(); ++i) g.step();
}

TEST(ArmMotion, TheArmFollowsTheWaypointsThroughItsServos) {
  Game g(default_arm_model(), default_scene_def(), small_game());
  const JointVector q0 = g.world().joint_state(ArmId::kPusher).q;
  const JointVector mid = q0 + (wrist_target(q0) - q0) * 0.5 + JointVector::Unit(3) * 0.2;
  const JointVector goal = wrist_target(q0);
  ASSERT_FALSE(g.move_arm(ArmId::kPusher, {q0, mid, goal}).has_value());
  EXPECT_TRUE(g.moving(ArmId::kPusher));
  EXPECT_FALSE(g.moving(ArmId::kStacker));
  EXPECT_EQ(g.activity(ArmId::kPusher).phase, "moving");
  // it passes near the middle waypoint (the trajectory stops there) and ends at the goal
  double closest_to_mid = 1e9;
  for (uint64_t i = 0; i < kMaxSteps && g.moving(); ++i) {
    g.step();
    closest_to_mid = std::min(
        closest_to_mid, (g.world().joint_state(ArmId::kPusher).q - mid).cwiseAbs().maxCoeff());
  }
  EXPECT_FALSE(g.moving());
  EXPECT_EQ(g.activity(ArmId::kPusher).phase, "idle");
  EXPECT_LT(closest_to_mid, 0.01);
  const JointVector q1 = g.world().joint_state(ArmId::kPusher).q;
  EXPECT_LT((q1 - goal).cwiseAbs().maxCoeff(), kServoTolerance) << q1.transpose();
  // the other arm has not moved
  const JointVector s1 = g.world().joint_state(ArmId::kStacker).q;
  EXPECT_LT((s1 - default_scene_def().arms[1].q_home).cwiseAbs().maxCoeff(), kServoTolerance);
}

TEST(ArmMotion, BadWaypointsAreRefusedInWordsAndNothingMoves) {
  Game g(default_arm_model(), default_scene_def(), small_game());
  const JointVector q0 = g.world().joint_state(ArmId::kPusher).q;
  // the first waypoint is not where the arm is
  JointVector away = q0;
  away[0] += 0.2;
  auto r = g.move_arm(ArmId::kPusher, {away, q0});
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->code, "bad_move");
  EXPECT_NE(r->message.find("waypoints[0]"), std::string::npos) << r->message;
  // not finite
  JointVector nan = q0;
  nan[2] = std::numeric_limits<double>::quiet_NaN();
  r = g.move_arm(ArmId::kPusher, {q0, nan});
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->message.find("waypoints[1][2]"), std::string::npos) << r->message;
  // out of the joint limits
  JointVector far = q0;
  far[1] = default_arm_model().limits[1].upper + 0.1;
  r = g.move_arm(ArmId::kPusher, {q0, far});
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->message.find("limits"), std::string::npos) << r->message;
  r = g.move_arm(ArmId::kPusher, {});
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(g.moving());
}

TEST(ArmMotion, NoMoveDuringATurnAndNoTurnDuringAMove) {
  Game g(default_arm_model(), default_scene_def(), small_game());
  const JointVector q0 = g.world().joint_state(ArmId::kStacker).q;
  ASSERT_FALSE(g.move_arm(ArmId::kStacker, {q0, wrist_target(q0)}).has_value());
  const auto refused = g.select(1);  // a middle block of the bottom level
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->code, "busy");
  EXPECT_NE(refused->message.find("stacker"), std::string::npos) << refused->message;
  run_until_still(g);
  ASSERT_FALSE(g.select(1).has_value()) << "a turn may start once the arm is still";
  ASSERT_TRUE(g.busy());
  const JointVector p0 = g.world().joint_state(ArmId::kPusher).q;
  const auto r = g.move_arm(ArmId::kPusher, {p0, wrist_target(p0)});
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->code, "busy");
}

TEST(ArmMotion, ALabSessionReplaysBitForBit) {
  const std::string path = temp_path("replay");
  {
    Game g(default_arm_model(), default_scene_def(), small_game(path));
    for (int i = 0; i < 40; ++i) g.step();
    const JointVector q0 = g.world().joint_state(ArmId::kPusher).q;
    ASSERT_FALSE(g.move_arm(ArmId::kPusher, {q0, wrist_target(q0)}).has_value());
    for (int i = 0; i < 100; ++i) g.step();
    // a second move replaces the first mid-way, from where the arm is now
    const JointVector q1 = g.world().joint_state(ArmId::kPusher).q;
    ASSERT_FALSE(g.move_arm(ArmId::kPusher, {q1, q0}).has_value());
    const JointVector s0 = g.world().joint_state(ArmId::kStacker).q;
    ASSERT_FALSE(g.move_arm(ArmId::kStacker, {s0, wrist_target(s0)}).has_value());
    run_until_still(g);
    for (int i = 0; i < 60; ++i) g.step();
    g.close_session();
  }
  const Session s = read_session(path);
  const ReplayReport r = replay_session(s, default_arm_model(), default_scene_def());
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.commands, 3);
  EXPECT_GT(r.hashes_checked, 10);

  // a waypoint changed by a hair: the first hash after it differs
  Session tampered = s;
  for (SessionEntry& e : tampered.entries)
    if (e.type == EntryType::kCommand && e.body.value("op", "") == "move_arm") {
      e.body["waypoints"][1][5] = e.body["waypoints"][1][5].get<double>() + 1e-3;
      break;
    }
  const ReplayReport t = replay_session(tampered, default_arm_model(), default_scene_def());
  EXPECT_FALSE(t.ok);
  EXPECT_TRUE(t.first_mismatch_step.has_value()) << t.message;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace jenga::game
