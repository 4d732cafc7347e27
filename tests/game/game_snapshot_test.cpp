#include "game/game_snapshot.h"

#include <gtest/gtest.h>

#include "game/game.h"
#include "robots/model_io.h"

namespace jenga::game {
namespace {

GameOptions eight_levels(Mode mode = Mode::kOnePlayer) {
  GameOptions o;
  o.levels = 8;  // the seed's 24-block tower
  o.seed = 5;
  o.mode = mode;
  return o;
}

// for every block id (and one past the last), the snapshot's answer is what
// a select then does: the one policy. Each select is tried on a game of its
// own so that an accepted one does not change the next answer
void expect_snapshot_answers_select(const GameOptions& o, const std::vector<uint32_t>& before) {
  Game probe(default_arm_model(), default_scene_def(), o);
  for (uint32_t b : before) ASSERT_FALSE(probe.select(b).has_value()) << "block " << b;
  const GameSnapshot snap = probe.snapshot();
  const uint32_t n = static_cast<uint32_t>(snap.blocks.size());
  ASSERT_EQ(n, 24u);
  for (uint32_t id = 0; id <= n; ++id) {
    const auto answer = snap.can_select(id);
    Game g(default_arm_model(), default_scene_def(), o);
    for (uint32_t b : before) ASSERT_FALSE(g.select(b).has_value());
    const auto refused = g.select(id);
    if (!answer && refused && refused->code == "cannot_take") {
      // the one answer the snapshot cannot know beforehand: the take is
      // planned when the block is selected; from then on the snapshot says so
      const auto now = g.snapshot().can_select(id);
      ASSERT_TRUE(now.has_value()) << "block " << id;
      EXPECT_EQ(now->code, "cannot_take") << "block " << id;
      continue;
    }
    ASSERT_EQ(answer.has_value(), refused.has_value())
        << "block " << id << ": snapshot says " << (answer ? answer->code : "yes") << ", select says "
        << (refused ? refused->code : "yes");
    if (answer) {
      EXPECT_EQ(answer->code, refused->code) << "block " << id;
      EXPECT_EQ(answer->message, refused->message) << "block " << id;
    }
  }
}

TEST(GameSnapshot, EveryBlocksAnswerIsWhatSelectDoesOnAFreshTower) {
  expect_snapshot_answers_select(eight_levels(), {});
}

TEST(GameSnapshot, EveryBlocksAnswerIsWhatSelectDoesDuringATurn) {
  // one player: the first select starts a turn, the next one would queue
  expect_snapshot_answers_select(eight_levels(), {4});
  // two players: during a turn every select is busy
  expect_snapshot_answers_select(eight_levels(Mode::kTwoPlayer), {4});
}

TEST(GameSnapshot, TellsTheTurnTheQueueAndTheRefusalsInWords) {
  Game game(default_arm_model(), default_scene_def(), eight_levels());
  GameSnapshot s = game.snapshot();
  EXPECT_FALSE(s.busy());
  EXPECT_FALSE(s.next.has_value());
  EXPECT_EQ(s.turns(), 0u);
  EXPECT_EQ(s.top_level, 7);
  EXPECT_EQ(s.highest_complete_level, 7);
  EXPECT_EQ(s.players, 1);
  // the top level may not be taken, and the words say why
  const auto top = s.can_select(7 * 3 + 1);
  ASSERT_TRUE(top.has_value());
  EXPECT_EQ(top->code, "illegal");
  EXPECT_FALSE(top->message.empty());
  ASSERT_TRUE(s.block(4)->slot.has_value());
  EXPECT_EQ(s.block(4)->slot->level, 1);
  EXPECT_EQ(s.block(4)->slot->slot, 1);
  EXPECT_EQ(s.can_select(999)->code, "unknown_block");

  ASSERT_FALSE(game.select(4).has_value());
  ASSERT_FALSE(game.select(10).has_value());  // queued behind it
  s = game.snapshot();
  ASSERT_TRUE(s.turn.has_value());
  EXPECT_EQ(s.turn->block, 4u);
  ASSERT_TRUE(s.turn->phase.has_value());
  EXPECT_EQ(*s.turn->phase, Phase::kPusherApproach);
  ASSERT_TRUE(s.next.has_value());
  EXPECT_EQ(s.next->block, 10u);
  EXPECT_FALSE(s.next->phase.has_value());
  EXPECT_EQ(s.highlighted(), (std::vector<uint32_t>{4, 10}));
  EXPECT_FALSE(s.block(4)->slot.has_value());  // in play: out of the books
  // a third select is busy, and names the queued block
  const auto busy = s.can_select(13);
  ASSERT_TRUE(busy.has_value());
  EXPECT_EQ(busy->code, "busy");
  EXPECT_NE(busy->message.find("block 10 is queued"), std::string::npos) << busy->message;
  EXPECT_EQ(s.arms[arm_index(ArmId::kPusher)].phase, "approaching");
}

TEST(GameSnapshot, IsAValueThatLaterStepsDoNotChange) {
  Game game(default_arm_model(), default_scene_def(), eight_levels());
  ASSERT_FALSE(game.select(4).has_value());
  const GameSnapshot before = game.snapshot();
  for (int i = 0; i < 200; ++i) game.step();
  const GameSnapshot after = game.snapshot();
  EXPECT_EQ(before.step + 200, after.step);
  EXPECT_LT(before.turn->elapsed, after.turn->elapsed);
  EXPECT_EQ(before.history.get(), after.history.get());  // no turn ended: the history is shared, not copied
}

}  // namespace
}  // namespace jenga::game
