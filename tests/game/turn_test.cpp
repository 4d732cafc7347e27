#include "game/turn.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <limits>

#include "game/game.h"
#include "game/replay.h"
#include "game/skills/take_skill.h"
#include "planners/arm_spheres.h"
#include "robots/ik.h"
#include "robots/model_io.h"
#include "tests/game/skills/skill_world.h"

namespace jenga::game {
namespace {

// a placed block rests within this of its slot's nominal pose: the cup lets
// go on the slot and the block settles on blocks with tolerances of a few
// tenths of a mm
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
  // the placement was verified: the block lies where it was put down
  ASSERT_TRUE(r.placed.has_value());
  EXPECT_LT(r.placed->lateral, 0.003);
  EXPECT_LT(std::abs(r.placed->vertical), 0.003);
  EXPECT_EQ(r.reason.find("slid"), std::string::npos) << r.reason;
  // the tower was watched through every phase, and no arm touched it unplanned
  EXPECT_GE(r.watch.size(), r.phases.size());
  EXPECT_TRUE(r.touches.empty()) << "an arm touched block " << r.touches.front().block << " while "
                                 << to_string(r.touches.front().phase);
}

// the pusher's joints with the stick tip `depth` past the end face of
// `block`, on its push line, on the branch nearest to where the arm is
JointVector stick_in(const Game& game, uint32_t block, double depth) {
  const World& w = game.world();
  const PushLine line = tower_push_line(w, game.options().turn, w.block(BlockId{block}));
  const Eigen::Isometry3d X_WT = push_to(pre_push_pose(line, 0.0), line, depth);
  const ArmModel& model = w.model();
  const AnalyticIk ik(model);
  const AnalyticIkResult sols =
      ik.solve(w.base_pose(ArmId::kPusher).inverse() * X_WT, model.tool(w.scene().arms[0].tool).X_FT);
  const JointVector q0 = w.joint_state(ArmId::kPusher).q;
  JointVector best = q0;
  double best_d = 1e9;
  for (const IkSolution& s : sols.solutions) {
    const JointVector q = unwrap_near(model, s.q, q0);
    if ((q - q0).norm() < best_d) best_d = (q - q0).norm(), best = q;
  }
  EXPECT_LT(best_d, 1e9) << "no IK solution";
  return best;
}

TEST(Turn, AStickLeftInTheTowerBacksOutAndGoesHomeBeforeTheNextPush) {
  Game game(default_arm_model(), default_scene_def(), eight_levels());
  // the lab drives the stick 1 cm into the end face of level 3's middle block
  const uint32_t stuck_in = 3 * 3 + 1;
  const JointVector q_before = stick_in(game, stuck_in, -0.02);
  const JointVector q_in = stick_in(game, stuck_in, 0.01);
  ASSERT_FALSE(game.move_arm(ArmId::kPusher, {game.world().joint_state(ArmId::kPusher).q, q_before, q_in}));
  const auto limit = static_cast<uint64_t>(kTurnLimit / game.world().dt());
  for (uint64_t i = 0; i < limit && game.moving(); ++i) game.step();
  ASSERT_FALSE(game.moving());
  // the stick is against the block, in the tower: every plan from here
  // would start in collision
  const planners::ArmSpheres pusher = planners::build_arm_spheres(game.world().model(), "stick");
  const planners::ArmSpheres stacker = planners::build_arm_spheres(game.world().model(), "suction");
  const SkillPlanner planner(game.world(), pusher, stacker, game.options().turn, 1);
  ASSERT_TRUE(planner.start_blocked(ArmId::kPusher)) << "the stick is not in the tower";
  // a player's next block gets a real attempt: the stick backs out along
  // its axis and goes home first
  const uint32_t block = 4 * 3 + 1;
  ASSERT_FALSE(game.select(block).has_value());
  game.run_turn(limit);
  ASSERT_FALSE(game.busy());
  const TurnResult& r = game.history().back();
  ASSERT_GE(r.phases.size(), 2u);
  EXPECT_EQ(r.phases[0].first, Phase::kPusherRecovering);
  EXPECT_EQ(r.phases[1].first, Phase::kPusherApproach);
  EXPECT_NE(r.outcome, Outcome::kFailed) << r.reason;
  EXPECT_NE(r.outcome, Outcome::kFallen) << r.reason;
}

TEST(Turn, ANeighbourDraggedAlongByThePushMakesThePusherBackOffRisky) {
  // a loaded edge block: it carries the level above, which its push drags
  // along. The tight threshold is set above its force, so that only the
  // watch can stop the push
  GameOptions o = eight_levels();
  o.turn.tight_force = 1.2;
  o.turn.tight_force_per_level = 0.0;
  Game game(default_arm_model(), default_scene_def(), o);
  const uint32_t block = 2 * 3 + 0;  // level 2, an edge block
  const Eigen::Vector3d start = game.world().block(BlockId{block}).X_WB.translation();
  ASSERT_FALSE(game.select(block).has_value());
  game.run_turn(static_cast<uint64_t>(kTurnLimit / game.world().dt()));
  ASSERT_FALSE(game.busy());
  const TurnResult& r = game.history().back();
  ASSERT_EQ(r.outcome, Outcome::kRisky) << r.reason;
  EXPECT_NE(r.reason.find("the pusher backed off"), std::string::npos) << r.reason;
  // it stopped early: the block is short of pushed out, and nothing else of
  // the turn ran (no stacker phase)
  const Eigen::Vector3d now = game.world().block(BlockId{block}).X_WB.translation();
  EXPECT_LT((now - start).norm(), o.turn.push_depth - 0.005);
  // then the tower settled before the turn ended (TurnDef::settle_after_backoff):
  // the next turn starts on a tower at rest
  ASSERT_FALSE(r.phases.empty());
  EXPECT_EQ(r.phases.back().first, Phase::kSettling);
  EXPECT_GE(r.end_time - r.phases.back().second, o.turn.settle_min);
  EXPECT_TRUE(game.world().awake_blocks() == 0 || r.end_time - r.phases.back().second >= o.turn.settle_max);
  for (size_t i = 0; i + 1 < r.phases.size(); ++i)
    EXPECT_EQ(phase_arm(r.phases[i].first), ArmId::kPusher) << to_string(r.phases[i].first);
  // the stick is out of the tower
  const Eigen::Vector3d tip = game.world().tool_pose(ArmId::kPusher).translation();
  EXPECT_GT(std::abs(tip.x()) + std::abs(tip.y()), 0.5 * game.world().tower().length);
  // no penalty; the block is back in its slot, and now refused as risky
  EXPECT_FALSE(game.over());
  EXPECT_EQ(game.score(0), 0);
  EXPECT_EQ(game.rules().slot_of(block)->level, 2);
  const auto again = game.select(block);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->code, "risky");
  EXPECT_TRUE(game.snapshot().blocks[block].risky);
}

TEST(Turn, ALevelDraggedAlongByThePullIsPutBackAndTheTurnEndsRisky) {
  // level 6's edge block, loaded: the push gives, but its pull drags the
  // top level along (the tight threshold is set above its force)
  GameOptions o = eight_levels();
  o.turn.tight_force = 1.2;
  o.turn.tight_force_per_level = 0.0;
  Game game(default_arm_model(), default_scene_def(), o);
  const uint32_t block = 6 * 3 + 0;
  ASSERT_FALSE(game.select(block).has_value());
  const auto limit = static_cast<uint64_t>(kTurnLimit / game.world().dt());
  std::optional<Eigen::Vector3d> pull_start;
  for (uint64_t i = 0; i < limit && game.busy(); ++i) {
    if (game.phase() == Phase::kPulling && !pull_start)
      pull_start = game.world().block(BlockId{block}).X_WB.translation();
    game.step();
  }
  ASSERT_FALSE(game.busy());
  ASSERT_TRUE(pull_start.has_value()) << "the turn never pulled";
  const TurnResult& r = game.history().back();
  ASSERT_EQ(r.outcome, Outcome::kRisky) << r.reason;
  EXPECT_NE(r.reason.find("while block 18 was pulled: the stacker put it back"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  // it went back along the pull (and took the level that came along with
  // it): the block lies where the pull began, still in its level
  const Eigen::Vector3d now = game.world().block(BlockId{block}).X_WB.translation();
  EXPECT_LT((now - *pull_start).norm(), 0.004);
  EXPECT_EQ(game.rules().slot_of(block)->level, 6);
  EXPECT_FALSE(game.world().held_block(ArmId::kStacker).has_value());
  EXPECT_FALSE(game.over());
  EXPECT_EQ(game.select(block)->code, "risky");
  // and the next block gets a real turn
  ASSERT_FALSE(game.select(3 * 3 + 1).has_value());
  game.run_turn(limit);
  ASSERT_FALSE(game.busy());
  EXPECT_NE(game.history().back().outcome, Outcome::kFailed) << game.history().back().reason;
  EXPECT_NE(game.history().back().outcome, Outcome::kFallen) << game.history().back().reason;
}

TEST(Turn, ABlockOverALoneMiddleWouldTipOncePushedOutAndIsRefusedBeforeAnythingMoves) {
  // level 2 loses both edge blocks: level 3 rests on its middle only, 12.5 mm
  // each side of the axis, and a block pushed out 36 mm for the cup would
  // tip over that edge (seen in autoplay: the cup then found nothing to grip)
  GameOptions o = eight_levels();
  o.seed = 4;  // (a tower whose level 2 gives both edge blocks)
  Game game(default_arm_model(), default_scene_def(), o);
  const auto limit = static_cast<uint64_t>(kTurnLimit / game.world().dt());
  for (uint32_t edge : {2u * 3 + 0, 2u * 3 + 2}) {
    ASSERT_FALSE(game.select(edge).has_value());
    game.run_turn(limit);
    ASSERT_FALSE(game.busy());
    ASSERT_EQ(game.history().back().outcome, Outcome::kStanding) << game.history().back().reason;
  }
  ASSERT_FALSE(game.rules().block_at({2, 0}) || game.rules().block_at({2, 2}));
  const uint64_t hash = game.world().state_hash();
  const size_t turns = game.history().size();
  for (int slot = 0; slot < kBlocksPerLevel; ++slot) {
    const uint32_t block = *game.rules().block_at({3, slot});
    const PushLine line = tower_push_line(game.world(), game.options().turn, game.world().block(BlockId{block}));
    const auto reach = support_reach(game.world(), game.rules(), block, line.dir_W);
    ASSERT_TRUE(reach.has_value());
    EXPECT_LT(*reach, 0.015) << "block " << block;
    const auto refused = game.select(block);
    ASSERT_TRUE(refused.has_value()) << "block " << block;
    EXPECT_EQ(refused->code, "cannot_take");
    EXPECT_NE(refused->message.find("would tip once pushed out: level 2 holds it up only"), std::string::npos)
        << refused->message;
  }
  // nothing moved, nothing was played
  EXPECT_EQ(game.world().state_hash(), hash);
  EXPECT_EQ(game.history().size(), turns);
  // a block over a full level is held up past the push: level 4 goes on
  const uint32_t ok = *game.rules().block_at({4, 1});
  const PushLine line = tower_push_line(game.world(), game.options().turn, game.world().block(BlockId{ok}));
  EXPECT_GT(*support_reach(game.world(), game.rules(), ok, line.dir_W),
            line.depth + game.options().turn.push_slide);
  EXPECT_FALSE(game.select(ok).has_value());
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
  EXPECT_FALSE(game.block_in_play().has_value());
  EXPECT_EQ(game.world().state_hash(), hash);  // refusals change nothing
  ASSERT_FALSE(game.select(4).has_value());
  EXPECT_EQ(game.block_in_play(), std::optional<uint32_t>(4));
  ASSERT_TRUE(game.snapshot().turn.has_value());
  EXPECT_EQ(game.snapshot().turn->block, 4u);
  // during a turn one selection is queued; a second one is busy
  EXPECT_TRUE(game.can_queue());
  ASSERT_FALSE(game.select(1).has_value());
  EXPECT_FALSE(game.can_queue());
  ASSERT_TRUE(game.snapshot().next.has_value());
  EXPECT_EQ(game.snapshot().next->block, 1u);
  EXPECT_FALSE(game.snapshot().next->phase.has_value());  // queued: its push has not started
  const auto busy = game.select(2);
  ASSERT_TRUE(busy.has_value());
  EXPECT_EQ(busy->code, "busy");
  EXPECT_NE(busy->message.find("block 1 is queued"), std::string::npos) << busy->message;
  const auto in_play = game.select(4);
  ASSERT_TRUE(in_play.has_value());
  EXPECT_EQ(in_play->code, "busy");
}

TEST(Turn, InATwoPlayerGameNothingIsQueued) {
  GameOptions o = eight_levels();
  o.mode = Mode::kTwoPlayer;
  Game game(default_arm_model(), default_scene_def(), o);
  ASSERT_FALSE(game.select(4).has_value());
  EXPECT_FALSE(game.can_queue());
  const auto busy = game.select(1);
  ASSERT_TRUE(busy.has_value());
  EXPECT_EQ(busy->code, "busy");
  EXPECT_NE(busy->message.find("two-player"), std::string::npos) << busy->message;
}

// the smallest gap between the two arms' collision spheres (< 0: they overlap)
double arm_gap(const Game& game, const planners::ArmSpheres& pusher, const planners::ArmSpheres& stacker) {
  const World& w = game.world();
  const auto a = planners::world_balls(pusher, w.base_pose(ArmId::kPusher), w.joint_state(ArmId::kPusher).q);
  const auto b = planners::world_balls(stacker, w.base_pose(ArmId::kStacker), w.joint_state(ArmId::kStacker).q);
  double gap = std::numeric_limits<double>::infinity();
  for (const auto& x : a)
    for (const auto& y : b) gap = std::min(gap, (x.c - y.c).norm() - x.r - y.r);
  return gap;
}

// a block selected during a turn is queued; the pusher sets off for it once
// the block in play is in the cup, while the stacker carries and places it,
// and pushes once that turn is over (the tower settled); the arms never meet
TEST(Turn, AQueuedPushRunsWhileTheStackerCarriesAndTheArmsNeverMeet) {
  GameOptions o = eight_levels();
  o.record_path = (std::filesystem::temp_directory_path() / ("jenga_turn_test_queued_" + std::to_string(::getpid()) + ".jsonl")).string();
  Game game(default_arm_model(), default_scene_def(), o);
  const uint32_t first = 3 * 3 + 1, second = 4 * 3 + 1;  // levels 3 and 4, middle
  ASSERT_FALSE(game.select(first).has_value());
  const auto steps = static_cast<uint64_t>(2 * kTurnLimit / game.world().dt());
  uint64_t i = 0;
  for (; i < steps && game.phase() != Phase::kPulling; ++i) game.step();
  ASSERT_EQ(game.phase(), Phase::kPulling);
  ASSERT_FALSE(game.select(second).has_value());
  const planners::ArmSpheres pusher = planners::build_arm_spheres(default_arm_model(), default_scene_def().arms[0].tool);
  const planners::ArmSpheres stacker = planners::build_arm_spheres(default_arm_model(), default_scene_def().arms[1].tool);
  double gap = std::numeric_limits<double>::infinity();
  bool overlapped = false;  // the pusher approached the next block while the stacker worked on the one before
  for (; i < steps && game.history().size() < 2; ++i) {
    game.step();
    if (i % 10 != 0) continue;
    gap = std::min(gap, arm_gap(game, pusher, stacker));
    const GameSnapshot s = game.snapshot();
    if (s.next && s.next->phase && s.turn && s.turn->block == first &&
        game.activity(ArmId::kPusher).phase == "approaching")
      overlapped = true;
  }
  ASSERT_EQ(game.history().size(), 2u) << "the turns did not finish";
  const TurnResult& a = game.history()[0];
  const TurnResult& b = game.history()[1];
  EXPECT_EQ(a.block, first);
  EXPECT_EQ(a.outcome, Outcome::kStanding) << a.reason;
  EXPECT_EQ(b.block, second);
  EXPECT_EQ(b.outcome, Outcome::kStanding) << b.reason;
  EXPECT_TRUE(overlapped) << "the pusher did not set off while the stacker carried";
  EXPECT_LT(b.start_time, a.end_time);
  // ... and touched the tower only once the turn before was over
  const auto push = std::find_if(b.phases.begin(), b.phases.end(), [](const auto& p) { return p.first == Phase::kPushing; });
  ASSERT_NE(push, b.phases.end());
  EXPECT_GE(push->second, a.end_time);
  EXPECT_GT(gap, 0.0) << "the arms' collision spheres met";
  // the second block went to the slot after the first
  ASSERT_TRUE(a.to && b.to);
  EXPECT_EQ(a.to->level, 8);
  EXPECT_EQ(a.to->slot, 1);
  EXPECT_EQ(b.to->level, 8);
  EXPECT_EQ(b.to->slot, 0);
  // the session, with its queued selection, replays bit for bit
  game.close_session();
  const ReplayReport replay = replay_session(read_session(o.record_path), default_arm_model(), default_scene_def());
  EXPECT_TRUE(replay.ok) << replay.message;
  EXPECT_EQ(replay.commands, 2);
  EXPECT_EQ(replay.turns.size(), 2u);
  std::filesystem::remove(o.record_path);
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
  // nor the watch: the loaded edge block drags the level above a few mm
  o.turn.watch_moved = 0.05;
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

// a turn built without a Game: the world, the books and the arms' spheres are all it needs
struct Bare {
  testing::SkillWorld w;
  TurnContext context() { return TurnContext{w.world, w.rules, w.pusher_spheres, w.stacker_spheres, w.def}; }
};

TEST(Turn, WithoutAGameARefusedTurnLeavesTheBooksAsTheyWere) {
  Bare b;
  b.w.def.pull_clearance = 0.6;  // a pull far beyond the stacker's reach
  const uint32_t block = testing::SkillWorld::middle(3);
  Turn turn(b.context(), TurnStart{block, 1, false});
  ASSERT_TRUE(turn.refusal().has_value());
  EXPECT_TRUE(turn.done());
  EXPECT_TRUE(turn.result().phases.empty()) << "nothing began";
  ASSERT_TRUE(b.w.rules.slot_of(block).has_value());
  EXPECT_EQ(*b.w.rules.slot_of(block), (LevelSlot{3, 1}));
  EXPECT_TRUE(b.w.rules.in_play().empty());
  EXPECT_EQ(turn.activity(ArmId::kPusher).phase, "idle") << "no arm is commanded";
  EXPECT_EQ(turn.activity(ArmId::kStacker).phase, "idle");
}

TEST(Turn, WithoutAGameAMiddleBlockEndsOnTop) {
  Bare b;
  const uint32_t block = testing::SkillWorld::middle(3);
  Turn turn(b.context(), TurnStart{block, 7, false});
  ASSERT_FALSE(turn.refusal().has_value());
  EXPECT_EQ(turn.phase(), Phase::kPusherApproach);
  EXPECT_TRUE(b.w.rules.in_play(block)) << "taken from the books once the turn goes ahead";
  const auto limit = static_cast<uint64_t>(kTurnLimit / b.w.world.dt());
  for (uint64_t i = 0; i < limit && !turn.done(); ++i) {
    turn.before_step();
    b.w.world.step();
    turn.after_step();
  }
  ASSERT_TRUE(turn.done()) << "stuck in " << to_string(turn.phase());
  const TurnResult& r = turn.result();
  ASSERT_EQ(r.outcome, Outcome::kStanding) << r.reason;
  ASSERT_TRUE(r.to.has_value());
  EXPECT_EQ(r.to->level, 8);
  EXPECT_EQ(b.w.rules.slot_of(block)->level, 8);
  EXPECT_EQ(r.phases.front().first, Phase::kPusherApproach);
  EXPECT_EQ(r.phases.back().first, Phase::kSettling);
}

// issue 17's recovery: in the honest autoplay game of seed 14351 (18
// levels), turn 35 pushes block 27 (level 9) and tilts block 33 two levels
// up against the stick; the straight back-off then starts against block 33.
// The pusher backs out as after a failure, the turn ends risky (it failed
// before TurnDef::backoff_recovers), and both arms are home
TEST(Turn, ARiskyPushWhoseBackOffStartsAgainstABlockBacksOutAndEndsRisky) {
  GameOptions o;
  o.levels = 18;
  o.seed = 14351;
  o.mode = Mode::kAutoplay;
  o.turn.place_check_margin = false;  // the game of this seed as it was played when the case was found
  Game g(default_arm_model(), default_scene_def(), o);
  const auto max_steps = static_cast<uint64_t>(400.0 / g.world().dt());
  for (uint64_t i = 0; i < max_steps && g.history().size() < 35 && !g.over(); ++i) g.step();
  ASSERT_GE(g.history().size(), 35u);
  for (size_t k = 0; k < 35; ++k)
    EXPECT_NE(g.history()[k].outcome, Outcome::kFailed) << "turn " << k + 1 << ": " << g.history()[k].reason;
  const TurnResult& r = g.history()[34];
  EXPECT_EQ(r.block, 27u);
  EXPECT_EQ(r.outcome, Outcome::kRisky) << r.reason;
  EXPECT_NE(r.reason.find("the pusher backed out with the blocks left out of the check"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("start in collision: tool against box 'block 33'"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  // home, both of them (the servos within a mrad)
  for (const ArmId arm : {ArmId::kPusher, ArmId::kStacker}) {
    const JointVector q = g.world().joint_state(arm).q;
    EXPECT_LT((q - default_scene_def().arms[arm_index(arm)].q_home).cwiseAbs().maxCoeff(), 1e-3) << to_string(arm);
  }
}

// Plays `blocks` in order on an 18-level tower of `seed`, once with the
// TurnDef switch `mends` on and once off: every turn before the last stands
// (or ends tight or risky) either way; the last, `blocks`' final one, stands
// with the switch on and fails with `failure` in its reason without it
// (`later`: switches added since that also mend it, off with it)
void expect_the_switch_mends_the_last_turn(uint64_t seed, const std::vector<uint32_t>& blocks, bool TurnDef::* mends,
                                           const std::string& failure, Outcome mended = Outcome::kStanding,
                                           const std::vector<bool TurnDef::*>& later = {}) {
  for (const bool on : {true, false}) {
    SCOPED_TRACE(on ? "switch on" : "switch off");
    GameOptions o;
    o.levels = 18;
    o.seed = seed;
    o.turn.*mends = on;
    if (!on)
      for (bool TurnDef::* s : later) o.turn.*s = false;
    Game g(default_arm_model(), default_scene_def(), o);
    const auto max_steps = static_cast<uint64_t>(60.0 / g.world().dt());
    for (const uint32_t block : blocks) {
      ASSERT_FALSE(g.select(block)) << "block " << block;
      g.run_turn(max_steps);
      ASSERT_FALSE(g.busy());
      ASSERT_FALSE(g.over()) << g.over_reason();
    }
    ASSERT_EQ(g.history().size(), blocks.size());
    for (size_t k = 0; k + 1 < blocks.size(); ++k)
      EXPECT_NE(g.history()[k].outcome, Outcome::kFailed) << "turn " << k + 1 << ": " << g.history()[k].reason;
    const TurnResult& r = g.history().back();
    EXPECT_EQ(r.block, blocks.back());
    if (on) {
      EXPECT_EQ(r.outcome, mended) << r.reason;
    } else {
      EXPECT_EQ(r.outcome, Outcome::kFailed);
      EXPECT_NE(r.reason.find(failure), std::string::npos) << r.reason;
    }
  }
}

// Seed 15831, the blocks its autoplay took: the 25th, block 7 of level 2,
// pushed out against 1.85 N, was gripped a degree and a half turned from
// where the take planned the grip, and from there the cup's roll could not
// reach the place on level 23 ("stacker cannot carry the block over the
// tower: no IK solution reaches it"), though the roll had passed the take's
// place check. With the check's margin (TurnDef::place_check_margin) the take
// leaves that roll out and the block is placed; without it (and without the
// later carry check, take_checks_carry, which leaves that roll out too) the
// turn fails
TEST(Turn, ARollThatCanPlaceOnlyWithTheGripExactlyAsPlannedIsNotTaken) {
  expect_the_switch_mends_the_last_turn(
      15831, {22, 34, 40, 28, 10, 16, 25, 31, 13, 43, 37, 19, 46, 27, 41, 49, 33, 47, 52, 53, 39, 51, 4, 23, 7},
      &TurnDef::place_check_margin, "carry the block over the tower: no IK solution", Outcome::kStanding,
      {&TurnDef::take_checks_carry});
}

// Seed 16515, the blocks its autoplay took: the straight pull of the 14th,
// block 14 of level 4, met a branch change at its last sample ("stacker cannot
// pull the block out in a straight line: joint jump at sample 70 of 71"),
// from where the servos had left the arm on the block. With
// TurnDef::pull_can_shorten the pull is planned again 4 mm shorter and the
// block is placed; without it the turn fails
TEST(Turn, APullWhoseEndTheArmCannotDoIsCutShortAndTheBlockPlaced) {
  expect_the_switch_mends_the_last_turn(16515, {37, 19, 25, 31, 13, 40, 22, 16, 34, 10, 23, 43, 32, 14},
                                        &TurnDef::pull_can_shorten, "pull the block out in a straight line: joint jump");
}

// Seed 17992, the blocks its autoplay took: the 35th, block 6 of level 2,
// was gripped with a cup roll from which the carry's hover over level 24 put
// the forearm into the top level ("stacker cannot carry the block over the
// tower: no IK solution from which the following straight moves stay clear
// of singularities"); the take's checks had found another roll that could
// carry. With TurnDef::take_checks_carry the approach goes only to rolls that
// can carry: none is reachable with the block as the push left it (turned 7
// degrees), and the turn ends risky before the cup touches it
TEST(Turn, ATakeGripsOnlyWithARollFromWhichTheCarryIsClearOfTheTower) {
  expect_the_switch_mends_the_last_turn(17992, {28, 16, 22, 34, 40, 19, 25, 31, 13, 37, 43, 42, 32, 18, 46, 21, 45, 47, 39, 23, 14, 12, 30, 52, 17, 44, 28, 3, 23, 21, 45, 47, 32, 0, 6},
                                        &TurnDef::take_checks_carry,
                                        "carry the block over the tower: no IK solution from which", Outcome::kRisky);
}

}  // namespace
}  // namespace jenga::game
