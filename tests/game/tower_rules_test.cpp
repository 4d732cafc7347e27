#include "game/tower_rules.h"

#include <gtest/gtest.h>

namespace jenga::game {
namespace {

struct Fixture {
  SceneDef scene = default_scene_def();
  TowerDef tower = [] {
    TowerDef t;
    t.levels = 4;
    return t;
  }();
  std::vector<BlockPose> layout = nominal_tower_layout(tower, scene);
  TowerRules rules{tower, scene, layout};

  std::map<uint32_t, Eigen::Isometry3d> poses() const {
    std::map<uint32_t, Eigen::Isometry3d> m;
    for (const BlockPose& b : layout) m[b.id] = b.X_WB;
    return m;
  }
};

TEST(TowerRules, OnlyBlocksBelowTheHighestCompletedLevelAreLegal) {
  Fixture f;
  EXPECT_EQ(f.rules.top_level(), 3);
  EXPECT_EQ(f.rules.highest_complete_level(), 3);
  // levels 0..2 are legal, level 3 (the top, complete) is not
  EXPECT_EQ(f.rules.legal_blocks().size(), 9u);
  EXPECT_EQ(f.rules.legality(0), Refusal::kNone);
  EXPECT_EQ(f.rules.legality(3 * 3 + 1), Refusal::kAboveLimit);
  EXPECT_EQ(f.rules.legality(999), Refusal::kUnknownBlock);
}

TEST(TowerRules, IncompleteTopLevelMovesTheLimitDown) {
  Fixture f;
  f.rules.take(4);  // level 1, slot 1
  EXPECT_EQ(f.rules.legality(4), Refusal::kInPlay);
  // the top level 3 is complete, so a new level 4 starts crosswise, middle first
  const LevelSlot next = f.rules.next_placement();
  EXPECT_EQ(next, (LevelSlot{4, 1}));
  f.rules.place(4, next);
  EXPECT_EQ(f.rules.top_level(), 4);
  EXPECT_FALSE(f.rules.level_complete(4));
  // highest complete level is now 3: level 3 blocks become illegal, levels 0..2 stay legal
  EXPECT_EQ(f.rules.highest_complete_level(), 3);
  EXPECT_EQ(f.rules.legality(9), Refusal::kAboveLimit);
  EXPECT_EQ(f.rules.legality(3), Refusal::kNone);
  // the level the block left is no longer complete, but its remaining blocks stay legal
  EXPECT_EQ(f.rules.legality(5), Refusal::kNone);
  // the next two placements fill the sides of level 4
  EXPECT_EQ(f.rules.next_placement(), (LevelSlot{4, 0}));
}

TEST(TowerRules, TakenBlockIsNotInTheTower) {
  Fixture f;
  f.rules.take(0);
  EXPECT_EQ(f.rules.legality(0), Refusal::kInPlay);
  f.rules.place(0, f.rules.next_placement());
  EXPECT_EQ(f.rules.slot_of(0)->level, 4);
  EXPECT_EQ(f.rules.legality(0), Refusal::kAboveLimit);
  EXPECT_THROW(f.rules.take(1000), std::invalid_argument);
}

TEST(TowerRules, SlotPoseIsCrosswiseToTheLevelBelow) {
  Fixture f;
  const Eigen::Isometry3d top = f.rules.slot_pose({3, 1});
  const Eigen::Isometry3d next = f.rules.slot_pose({4, 1});
  EXPECT_NEAR(next.translation().z() - top.translation().z(), f.tower.height, 1e-12);
  // long axes perpendicular
  EXPECT_NEAR(top.linear().col(0).dot(next.linear().col(0)), 0.0, 1e-12);
  // and the nominal layout's poses agree with slot_pose
  for (const BlockPose& b : f.layout)
    EXPECT_LT((f.rules.slot_pose({b.level, b.slot}).matrix() - b.X_WB.matrix()).norm(), 1e-12);
}

TEST(TowerRules, StandingTowerHasNotFallen) {
  Fixture f;
  EXPECT_FALSE(f.rules.check_fall(f.poses()).fallen);
}

TEST(TowerRules, DroppedBlockMeansFallenButNotTheOneInPlay) {
  Fixture f;
  auto poses = f.poses();
  poses[7].translation().z() -= kFallDrop * 1.5;
  const FallReport r = f.rules.check_fall(poses);
  EXPECT_TRUE(r.fallen);
  EXPECT_EQ(r.block, 7u);
  EXPECT_NE(r.reason.find("dropped"), std::string::npos);
  // the block in play may go anywhere
  f.rules.take(7);
  EXPECT_FALSE(f.rules.check_fall(poses).fallen);
}

TEST(TowerRules, SmallSettlingIsNotAFall) {
  Fixture f;
  auto poses = f.poses();
  poses[7].translation().z() -= kFallDrop * 0.5;
  poses[8].translation().x() += 0.005;
  EXPECT_FALSE(f.rules.check_fall(poses).fallen);
}

TEST(TowerRules, BlockOutOfTheFootprintMeansFallen) {
  Fixture f;
  auto poses = f.poses();
  poses[2].translation().x() += 0.5 * f.tower.length + kFootprintMargin + 0.002;
  const FallReport r = f.rules.check_fall(poses);
  EXPECT_TRUE(r.fallen);
  EXPECT_NE(r.reason.find("footprint"), std::string::npos);
}

TEST(TowerRules, DiscardedBlockIsOutOfTheGameAndNotJudged) {
  Fixture f;
  f.rules.take(4);
  f.rules.discard(4);
  EXPECT_EQ(f.rules.legality(4), Refusal::kNotInTower);
  EXPECT_TRUE(f.rules.in_play().empty());
  auto poses = f.poses();
  poses[4].translation() << 0.3, 0.0, 0.0;  // lying on the table
  EXPECT_FALSE(f.rules.check_fall(poses).fallen);
  EXPECT_THROW(f.rules.discard(5), std::invalid_argument);  // not in play
}

// a queued push: one block is carried to its reserved slot while the next is
// pushed out; the second goes to the slot after the reserved one, both are
// exempt from the referee while in play, and a placement ends the reservation
TEST(TowerRules, TwoBlocksInPlayWithAReservedSlot) {
  Fixture f;
  f.rules.take(4);
  const LevelSlot first = f.rules.next_placement();
  EXPECT_EQ(first, (LevelSlot{4, 1}));
  f.rules.reserve(4, first);
  EXPECT_EQ(f.rules.next_placement(), (LevelSlot{4, 0}));
  EXPECT_THROW(f.rules.reserve(4, first), std::invalid_argument);  // the slot is taken (by itself)
  f.rules.take(1);
  EXPECT_EQ(f.rules.in_play().size(), 2u);
  EXPECT_EQ(f.rules.legality(1), Refusal::kInPlay);
  EXPECT_THROW(f.rules.reserve(7, {4, 2}), std::invalid_argument);  // 7 is not in play
  EXPECT_THROW(f.rules.place(1, first), std::invalid_argument);     // reserved for block 4
  auto poses = f.poses();
  poses[4].translation().z() += 0.2;  // carried over the tower
  poses[1].translation().x() += 0.03;  // pushed out
  EXPECT_FALSE(f.rules.check_fall(poses).fallen);
  f.rules.place(4, first);
  EXPECT_EQ(f.rules.next_placement(), (LevelSlot{4, 0}));
  f.rules.place(1, f.rules.next_placement());
  EXPECT_TRUE(f.rules.in_play().empty());
  EXPECT_EQ(f.rules.block_at({4, 0}), 1u);
}

TEST(TowerRules, DescribeSaysWhyInWords) {
  EXPECT_NE(describe(Refusal::kAboveLimit, 52).find("below the highest completed level"), std::string::npos);
  EXPECT_STREQ(to_string(Refusal::kInPlay), "in_play");
}

TEST(TowerRules, WithoutIsTheTakeOnACopy) {
  Fixture f;
  const uint32_t id = 4;  // level 1, middle
  const TowerRules taken = f.rules.without(id);
  EXPECT_FALSE(taken.slot_of(id).has_value());
  EXPECT_TRUE(taken.in_play(id));
  EXPECT_FALSE(taken.block_at({1, 1}).has_value());
  // the books it was made from are as they were
  ASSERT_TRUE(f.rules.slot_of(id).has_value());
  EXPECT_EQ(*f.rules.slot_of(id), (LevelSlot{1, 1}));
  EXPECT_FALSE(f.rules.in_play(id));
  // and the same as taking from them
  f.rules.take(id);
  EXPECT_EQ(taken.next_placement(), f.rules.next_placement());
  EXPECT_EQ(taken.top_level(), f.rules.top_level());
  EXPECT_THROW((void)f.rules.without(id), std::invalid_argument);  // in play already
}

TEST(TowerRules, BlocksInLevelsAreTheLevelsBlocksAndTheOneInPlay) {
  Fixture f;
  const uint32_t id = 4;
  f.rules.take(id);
  const std::set<uint32_t> around = blocks_in_levels(f.rules, 0, 2, id);
  EXPECT_EQ(around.size(), 9u);  // levels 0..2 with block 4 taken, and block 4
  EXPECT_TRUE(around.count(id));
  EXPECT_FALSE(around.count(9));  // level 3
  EXPECT_EQ(blocks_in_levels(f.rules, 5, 6, 1), (std::set<uint32_t>{1})) << "levels above the top are empty";
}

}  // namespace
}  // namespace jenga::game
