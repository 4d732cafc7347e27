#include "game/turn.h"

#include <gtest/gtest.h>

#include "game/game.h"
#include "robots/model_io.h"

namespace jenga::game {
namespace {

// a placed block rests within this of its slot's nominal pose: the cup lets
// go 2 mm above the slot and the block settles on blocks with tolerances of a
// few tenths of a mm
constexpr double kPlaceTol = 0.004;
// a full turn is about 20 s simulated; a turn still running after this is stuck
constexpr double kTurnLimit = 60.0;

GameOptions eight_levels() {
  GameOptions o;
  o.levels = 8;  // the seed's 24-block tower
  o.seed = 3;
  return o;
}

TEST(Turn, MiddleBlockIsPushedPulledAndPlacedOnTop) {
  Game game(default_arm_model(), default_scene_def(), eight_levels());
  const uint32_t block = 3 * 3 + 1;  // level 3, middle
  ASSERT_FALSE(game.select(block).has_value());
  EXPECT_TRUE(game.busy());
  game.run_turn(static_cast<uint64_t>(kTurnLimit / game.world().dt()));
  ASSERT_FALSE(game.busy()) << "the turn did not finish";
  const TurnResult& r = game.history().back();
  ASSERT_EQ(r.outcome, Outcome::kStanding) << r.reason;
  ASSERT_TRUE(r.to.has_value());
  EXPECT_EQ(r.to->level, 8);  // a new level on top of the 8
  EXPECT_GT(r.push_distance, 0.03);
  EXPECT_EQ(game.rules().slot_of(block)->level, 8);
  const Eigen::Isometry3d slot = game.rules().slot_pose(*r.to);
  const Eigen::Vector3d p = game.world().block(BlockId{block}).X_WB.translation();
  EXPECT_LT((p - slot.translation()).norm(), kPlaceTol) << p.transpose() << " vs " << slot.translation().transpose();
  EXPECT_EQ(game.score(0), 1);
  EXPECT_LT(r.end_time - r.start_time, kTurnLimit);
  // where the time went: the phases in order, pusher first, ending settled
  ASSERT_GE(r.phases.size(), 10u);
  EXPECT_EQ(r.phases.front().first, Phase::kPusherApproach);
  EXPECT_EQ(r.phases.back().first, Phase::kSettling);
  EXPECT_DOUBLE_EQ(r.phases.front().second, r.start_time);
  for (size_t i = 1; i < r.phases.size(); ++i) EXPECT_GE(r.phases[i].second, r.phases[i - 1].second);
}

TEST(Turn, ABlockTheStackerCouldNotTakeIsRefusedBeforeAnythingMoves) {
  GameOptions o = eight_levels();
  o.turn.pull_clearance = 0.6;  // a pull far beyond the stacker's reach
  Game game(default_arm_model(), default_scene_def(), o);
  const auto refused = game.select(3 * 3 + 1);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->code, "cannot_take");
  EXPECT_NE(refused->message.find("could not take block 10"), std::string::npos) << refused->message;
  EXPECT_FALSE(game.busy());
  EXPECT_TRUE(game.history().empty());
  EXPECT_EQ(game.rules().slot_of(10)->level, 3);  // still in its place in the books
  game.step();
  Game untouched(default_arm_model(), default_scene_def(), eight_levels());
  untouched.step();
  EXPECT_EQ(game.world().state_hash(), untouched.world().state_hash()) << "the refusal moved something";
}

TEST(Turn, SelectionsAreRefusedWhileBusyOrIllegal) {
  Game game(default_arm_model(), default_scene_def(), eight_levels());
  const auto above = game.select(7 * 3 + 1);  // the top level
  ASSERT_TRUE(above.has_value());
  EXPECT_EQ(above->code, "illegal");
  const auto unknown = game.select(999);
  ASSERT_TRUE(unknown.has_value());
  EXPECT_EQ(unknown->code, "unknown_block");
  const uint64_t hash = game.world().state_hash();
  EXPECT_FALSE(game.busy());
  EXPECT_EQ(game.world().state_hash(), hash);  // refusals change nothing
  ASSERT_FALSE(game.select(4).has_value());
  const auto busy = game.select(1);
  ASSERT_TRUE(busy.has_value());
  EXPECT_EQ(busy->code, "busy");
}

}  // namespace
}  // namespace jenga::game

namespace jenga::game {
namespace {

// the largest displacement of any block but `block` while the stacker pulls
// it out and lifts it (the part of the turn the grip acts in)
double turn_disturbance(const SceneDef& scene, uint32_t block, TurnResult* result) {
  // the grip is under test, not the tight detection: a loaded edge block
  // reads about 0.8 N, so the threshold is set above that
  GameOptions o = eight_levels();
  o.turn.tight_force = 1.2;
  o.turn.tight_force_per_level = 0.0;
  Game game(default_arm_model(), scene, o);
  EXPECT_FALSE(game.select(block).has_value());
  const auto positions = [&] {
    std::map<uint32_t, Eigen::Vector3d> p;
    for (const BlockState& b : game.world().blocks()) p[b.id.index] = b.X_WB.translation();
    return p;
  };
  const auto steps = static_cast<uint64_t>(kTurnLimit / game.world().dt());
  std::map<uint32_t, Eigen::Vector3d> before, after;
  for (uint64_t i = 0; i < steps && game.busy(); ++i) {
    const auto phase = game.phase();
    if (phase == Phase::kPulling && before.empty()) before = positions();
    if (phase == Phase::kCarrying && after.empty()) after = positions();
    game.step();
  }
  *result = game.history().back();
  EXPECT_FALSE(before.empty() || after.empty()) << "the turn never pulled and lifted: " << result->reason;
  double worst = 0.0;
  for (const auto& [id, p] : after)
    if (id != block) worst = std::max(worst, (p - before[id]).norm());
  return worst;
}

TEST(Turn, ACompliantGripDisturbsTheNeighboursLessThanARigidOne) {
  SceneDef rigid = default_scene_def();
  rigid.suction.grip_stiffness = 0.0;
  const SceneDef compliant = default_scene_def();
  ASSERT_GT(compliant.suction.grip_stiffness, 0.0);
  const uint32_t block = 2 * 3 + 0;  // level 2, an edge block: it carries the load
  TurnResult r_rigid, r_compliant;
  const double d_rigid = turn_disturbance(rigid, block, &r_rigid);
  const double d_compliant = turn_disturbance(compliant, block, &r_compliant);
  std::cout << "largest neighbour displacement over the pull and lift: rigid grip " << d_rigid * 1000 << " mm ("
            << to_string(r_rigid.outcome) << "), compliant " << d_compliant * 1000 << " mm ("
            << to_string(r_compliant.outcome) << ")\n";
  EXPECT_EQ(r_compliant.outcome, Outcome::kStanding) << r_compliant.reason;
  EXPECT_LE(d_compliant, d_rigid);
}

}  // namespace
}  // namespace jenga::game
