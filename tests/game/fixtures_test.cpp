// The committed fixture sessions (tests/fixtures/sessions, re-recorded by
// scripts/record-fixtures.sh when physics changes on purpose): each replays
// bit for bit, and its outcomes are what the game was recorded doing.
#include <gtest/gtest.h>

#include "game/replay.h"
#include "robots/model_io.h"

namespace jenga::game {
namespace {

std::string fixture(const std::string& name) { return std::string(JENGA_FIXTURES_DIR) + "/" + name; }

ReplayReport replay(const std::string& name, std::optional<BuildProgress>* build = nullptr, int* top = nullptr) {
  const Session s = read_session(fixture(name));
  EXPECT_TRUE(s.complete) << name << " has no end line";
  return replay_session(s, default_arm_model(), default_scene_def(), [&](const Game& g) {
    if (build && !g.building()) *build = g.build_progress();
    if (top) *top = g.rules().top_level();
  });
}

TEST(Fixtures, NormalGameReplaysAndEveryTurnStands) {
  const ReplayReport r = replay("normal.jsonl");
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_GT(r.hashes_checked, 20);
  ASSERT_EQ(r.turns.size(), 3u);
  for (const TurnResult& t : r.turns) EXPECT_EQ(t.outcome, Outcome::kStanding) << t.reason;
  EXPECT_EQ(r.turns.back().to->level, 8);  // the three blocks make a new level on top
}

TEST(Fixtures, FallGameReplaysAndEndsInAFall) {
  const ReplayReport r = replay("fall.jsonl");
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_FALSE(r.turns.empty());
  EXPECT_EQ(r.turns.back().outcome, Outcome::kFallen) << r.turns.back().reason;
  for (size_t i = 0; i + 1 < r.turns.size(); ++i) EXPECT_NE(r.turns[i].outcome, Outcome::kFallen);
}

TEST(Fixtures, BuildReplaysIntoAStandingEightLevelTower) {
  std::optional<BuildProgress> build;
  int top = -1;
  const ReplayReport r = replay("build.jsonl", &build, &top);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_TRUE(build.has_value());
  EXPECT_TRUE(build->ok) << build->reason;
  EXPECT_EQ(build->placed, 24);
  EXPECT_EQ(top, 7);  // levels 0..7
}

}  // namespace
}  // namespace jenga::game
