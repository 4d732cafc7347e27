// A game whose robots can start no turn ends, saying why (issue 17: a game
// never wedges): every legal block refused is the end, not an idle game
// that refuses every click for ever.
#include <gtest/gtest.h>

#include "game/game.h"
#include "robots/model_io.h"

namespace jenga::game {
namespace {

TEST(GameEnd, WhenTheStackerCanTakeNoLegalBlockTheGameEndsSayingWhy) {
  GameOptions o;
  o.levels = 4;
  o.seed = 20261221;
  // the pull would have to go half a metre past the tower: no pose over any
  // protruding end reaches so far, so the stacker can take no block
  o.turn.pull_clearance = 0.5;
  Game g(default_arm_model(), default_scene_def(), o);
  const std::vector<uint32_t> legal = g.rules().legal_blocks();
  ASSERT_GE(legal.size(), 3u);
  for (size_t i = 0; i < legal.size(); ++i) {
    EXPECT_FALSE(g.over()) << "over before block " << legal[i] << " was tried";
    const auto refused = g.select(legal[i]);
    ASSERT_TRUE(refused) << "block " << legal[i];
    EXPECT_EQ(refused->code, "cannot_take") << refused->message;
  }
  // the last refusal ended the game: no turn can start
  EXPECT_TRUE(g.over());
  EXPECT_FALSE(g.busy());
  EXPECT_NE(g.over_reason().find("the robots cannot go on"), std::string::npos) << g.over_reason();
  EXPECT_NE(g.over_reason().find("cannot take " + std::to_string(legal.size())), std::string::npos) << g.over_reason();
  const auto after = g.select(legal.front());
  ASSERT_TRUE(after);
  EXPECT_EQ(after->code, "game_over");
}

TEST(GameEnd, AutoplayWithNothingLeftToTryEndsTheGame) {
  GameOptions o;
  o.levels = 4;
  o.seed = 20261222;
  o.mode = Mode::kAutoplay;
  o.turn.pull_clearance = 0.5;
  Game g(default_arm_model(), default_scene_def(), o);
  // autoplay tries every candidate in its first step, each refused
  g.step();
  EXPECT_TRUE(g.over());
  EXPECT_TRUE(g.history().empty());  // nothing moved: no turn was played
  EXPECT_NE(g.over_reason().find("the robots cannot go on"), std::string::npos) << g.over_reason();
}

}  // namespace
}  // namespace jenga::game
