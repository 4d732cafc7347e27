#include "game/replay.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "robots/model_io.h"

namespace jenga::game {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("jenga_replay_test_" + name + "_" + std::to_string(::getpid()) + ".jsonl")).string();
}

// records a session: one player's turn on an 8-level tower, then some idle steps
std::string record(const std::string& name, const TurnDef& turn = {}) {
  GameOptions o;
  o.levels = 8;
  o.seed = 3;
  o.turn = turn;
  o.hash_every = 250;
  o.record_path = temp_path(name);
  Game g(default_arm_model(), default_scene_def(), o);
  for (int i = 0; i < 100; ++i) g.step();
  EXPECT_FALSE(g.select(10).has_value());
  g.run_turn(30000);
  for (int i = 0; i < 300; ++i) g.step();
  g.close_session();
  return o.record_path;
}

TEST(Replay, RecordedSessionReplaysBitForBit) {
  const std::string path = record("exact");
  const Session s = read_session(path);
  const ReplayReport r = replay_session(s, default_arm_model(), default_scene_def());
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_GT(r.hashes_checked, 10);
  EXPECT_EQ(r.commands, 1);
  ASSERT_EQ(r.turns.size(), 1u);
  EXPECT_FALSE(r.first_mismatch_step.has_value());
}

TEST(Replay, ASessionPlayedWithOtherTurnNumbersReplaysAsPlayed) {
  TurnDef turn;
  turn.push_speed_out = 0.03;  // a slower push, a slower carry: every hash after the push differs
  turn.velocity_scale = 0.5;
  const Session s = read_session(record("turndef", turn));
  ASSERT_TRUE(s.header.extra.contains("turn"));
  EXPECT_DOUBLE_EQ(s.header.extra["turn"]["velocity_scale"].get<double>(), 0.5);
  const ReplayReport r = replay_session(s, default_arm_model(), default_scene_def());
  EXPECT_TRUE(r.ok) << r.message;
  // the same session read with the turn numbers dropped from the header does not replay
  Session dropped = s;
  dropped.header.extra.erase("turn");
  const ReplayReport d = replay_session(dropped, default_arm_model(), default_scene_def());
  EXPECT_FALSE(d.ok);
}

TEST(Replay, ASessionFromBeforeTheFirstTryBudgetReadsTheBudgetItWasPlayedWith) {
  const Session s = read_session(record("budget"));
  ASSERT_TRUE(s.header.extra["turn"].contains("plan_first_iterations"));
  EXPECT_EQ(options_from_header(s.header).turn.plan_first_iterations, TurnDef{}.plan_first_iterations);
  // recorded before the field: each IK candidate's first try had a tenth of the budget
  SessionHeader old = s.header;
  old.extra["turn"].erase("plan_first_iterations");
  old.extra["turn"]["plan_iterations"] = 5000;
  const GameOptions o = options_from_header(old);
  EXPECT_EQ(o.turn.plan_iterations, 5000);
  EXPECT_EQ(o.turn.plan_first_iterations, 500);
}

// a switch recorded on in a new session's header, and read as off from a
// header written before the field existed
// (one session, recorded once, serves every switch)
void expect_off_when_recorded_before(const char* field, bool TurnDef::*on) {
  static const Session s = read_session(record("switches"));
  ASSERT_TRUE(s.header.extra["turn"].contains(field));
  EXPECT_TRUE(options_from_header(s.header).turn.*on);
  SessionHeader old = s.header;
  old.extra["turn"].erase(field);
  EXPECT_FALSE(options_from_header(old).turn.*on);
}

TEST(Replay, ASessionFromBeforeTheTippingRefusalPushesThoseBlocksAsItWasPlayed) {
  expect_off_when_recorded_before("refuse_tipping", &TurnDef::refuse_tipping);
}

TEST(Replay, ASessionFromBeforeTheSettleAfterABackOffEndsThoseTurnsAsItWasPlayed) {
  expect_off_when_recorded_before("settle_after_backoff", &TurnDef::settle_after_backoff);
}

TEST(Replay, ASessionFromBeforeTheRoomAtTheJointLimitsPlansAsItWasPlayed) {
  expect_off_when_recorded_before("limit_room", &TurnDef::limit_room);
}

TEST(Replay, ASessionFromBeforeTheCarryStartCheckTakesAsItWasPlayed) {
  expect_off_when_recorded_before("carry_start_checked", &TurnDef::carry_start_checked);
}

TEST(Replay, ASessionFromBeforeTheAstrayCheckEndsThoseTurnsFailedAsItWasPlayed) {
  expect_off_when_recorded_before("astray_is_risky", &TurnDef::astray_is_risky);
}

TEST(Replay, ASessionFromBeforeTheBackOffRecoveryEndsThoseTurnsFailedAsItWasPlayed) {
  expect_off_when_recorded_before("backoff_recovers", &TurnDef::backoff_recovers);
}

TEST(Replay, ASessionFromBeforeThePlaceCheckMarginTakesAsItWasPlayed) {
  expect_off_when_recorded_before("place_check_margin", &TurnDef::place_check_margin);
}

TEST(Replay, ASessionFromBeforeTheShorterPullEndsThoseTurnsFailedAsItWasPlayed) {
  expect_off_when_recorded_before("pull_can_shorten", &TurnDef::pull_can_shorten);
}

TEST(Replay, ASessionFromBeforeTheTakesCarryCheckTakesAsItWasPlayed) {
  expect_off_when_recorded_before("take_checks_carry", &TurnDef::take_checks_carry);
}

TEST(Replay, ABuildFromBeforeThePickForTheCarryPicksAsItWasBuilt) {
  GameOptions o;
  o.mode = Mode::kBuild;
  o.seed = 5;
  const Game g(default_arm_model(), default_scene_def(), o);
  SessionHeader h = g.session_header();
  ASSERT_TRUE(h.extra["build"].contains("pick_for_carry"));
  EXPECT_TRUE(options_from_header(h).build.pick_for_carry);
  h.extra["build"].erase("pick_for_carry");
  EXPECT_FALSE(options_from_header(h).build.pick_for_carry);
  // a value that is not a switch is a corrupt header, named
  h.extra["build"]["pick_for_carry"] = "yes";
  try {
    options_from_header(h);
    ADD_FAILURE() << "a string for pick_for_carry was read";
  } catch (const SessionError& e) {
    EXPECT_NE(std::string(e.what()).find("extra.build.pick_for_carry"), std::string::npos) << e.what();
  }
}

TEST(Replay, AChangedHashNamesTheFirstStepThatDiffers) {
  const std::string path = record("tampered");
  Session s = read_session(path);
  // flip one bit of the fifth recorded hash
  int seen = 0;
  uint64_t tampered_step = 0;
  for (SessionEntry& e : s.entries) {
    if (e.type != EntryType::kHash || ++seen != 5) continue;
    e.hash ^= 1;
    tampered_step = e.step;
  }
  const ReplayReport r = replay_session(s, default_arm_model(), default_scene_def());
  EXPECT_FALSE(r.ok);
  ASSERT_TRUE(r.first_mismatch_step.has_value());
  EXPECT_EQ(*r.first_mismatch_step, tampered_step);
  EXPECT_NE(r.message.find(std::to_string(tampered_step)), std::string::npos);
}

TEST(Replay, HeaderOfAnotherModeIsRefused) {
  const std::string path = record("mode");
  Session s = read_session(path);
  s.header.mode = "chess";
  EXPECT_THROW(replay_session(s, default_arm_model(), default_scene_def()), SessionError);
}

}  // namespace
}  // namespace jenga::game
