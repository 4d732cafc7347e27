// Look-ahead hints (game/hints.h): a fork tries a block's push without
// touching the live game, and says what the real turn then does.
#include "game/hints.h"

#include <gtest/gtest.h>

#include "robots/model_io.h"

namespace jenga::game {
namespace {

GameOptions eight_levels(uint64_t seed) {
  GameOptions o;
  o.levels = 8;
  o.seed = seed;
  return o;
}

// the real turn on `block` of a fresh game of `o`
std::optional<TurnResult> real_turn(const GameOptions& o, uint32_t block) {
  Game g(default_arm_model(), default_scene_def(), o);
  if (g.select(block)) return std::nullopt;
  g.run_turn(static_cast<uint64_t>(120.0 / g.world().dt()));
  return g.history().back();
}

TEST(Hints, AForkNeverTouchesTheLiveGame) {
  const GameOptions o = eight_levels(31);
  Game live(default_arm_model(), default_scene_def(), o);
  Game twin(default_arm_model(), default_scene_def(), o);  // the same game, without hints
  for (int i = 0; i < 100; ++i) live.step(), twin.step();
  const uint64_t before = live.world().state_hash();
  {
    HintFork fork(default_arm_model(), live);
    EXPECT_EQ(fork.state_hash(), before);  // the hints are of this state
    EXPECT_EQ(fork.step(), 100u);
    for (const uint32_t b : {7u, 10u}) ASSERT_TRUE(fork.try_block(b));
    // cancelled at once: nothing, and still nothing changed
    EXPECT_FALSE(fork.try_block(13, [] { return true; }));
  }
  EXPECT_EQ(live.world().state_hash(), before);
  // and the live game goes on as the one without hints, bit for bit
  ASSERT_FALSE(live.select(10));
  ASSERT_FALSE(twin.select(10));
  for (int i = 0; i < 1500; ++i) live.step(), twin.step();
  EXPECT_EQ(live.world().state_hash(), twin.world().state_hash());
}

TEST(Hints, ForkedPushesSayWhatTheRealTurnDoes) {
  // every legal block of a fresh 8-level tower (seed not used elsewhere):
  // the fork's prediction against the real turn from the same state
  const GameOptions o = eight_levels(20261221);
  Game g(default_arm_model(), default_scene_def(), o);
  HintFork fork(default_arm_model(), g);
  int tried = 0, matched = 0, clean = 0, tight = 0;
  for (const uint32_t b : legal_blocks(g)) {
    const auto h = fork.try_block(b);
    ASSERT_TRUE(h);
    const auto turn = real_turn(o, b);
    const Prediction real = turn ? prediction_of(turn->outcome) : Prediction::kFailed;
    if (turn && tried % 4 == 0) {
      // the whole turn played in the fork is the real turn, bit for bit
      // (jenga hints --check-in-fork stands on it)
      const TurnResult played = fork.play_block(b, 120.0);
      EXPECT_EQ(played.outcome, turn->outcome) << "block " << b;
      EXPECT_EQ(played.end_time, turn->end_time) << "block " << b;
      EXPECT_EQ(played.reason, turn->reason) << "block " << b;
    }
    // a tight or risky push is told in the real turn's words (the fork stops
    // as the pusher backs out, before the turn ends)
    if (turn && (real == Prediction::kTight || real == Prediction::kRisky) && h->prediction == real) {
      EXPECT_EQ(h->reason, turn->reason) << "block " << b;
    }
    ++tried;
    matched += h->prediction == real;
    clean += h->prediction == Prediction::kClean;
    tight += h->prediction == Prediction::kTight;
    EXPECT_EQ(to_string(h->prediction), std::string(to_string(real))) << "block " << b << ": " << h->reason;
  }
  EXPECT_GE(tried, 20);
  EXPECT_GT(clean, 0);  // both kinds occur: a test that could tell them apart
  EXPECT_GT(tight, 0);
  EXPECT_EQ(matched, tried);
}

TEST(Hints, AreRefusedWhileATurnIsUnderWay) {
  Game g(default_arm_model(), default_scene_def(), eight_levels(31));
  ASSERT_FALSE(g.select(10));
  g.step();
  EXPECT_THROW(HintFork(default_arm_model(), g), std::logic_error);
}

}  // namespace
}  // namespace jenga::game
