#include "game/skills/build.h"

#include <gtest/gtest.h>

#include "engine/vision/scatter.h"
#include "game/game.h"
#include "robots/model_io.h"

namespace jenga::game {
namespace {

// a build of 24 blocks takes about 9 s simulated a block; one still running
// after this is stuck
constexpr double kBuildLimit = 400.0;  // s
// a built block rests within this of its slot's nominal centre: the camera
// finds a block within about 1 mm and 1 degree, and the cup lets go 2 mm
// above the slot
constexpr double kBuiltTol = 0.004;  // m

GameOptions build_options(uint64_t seed) {
  GameOptions o;
  o.mode = Mode::kBuild;
  o.seed = seed;
  o.build.blocks = 24;
  return o;
}

void run_build(Game& g, double seconds = kBuildLimit) {
  const auto limit = static_cast<uint64_t>(seconds / g.world().dt());
  for (uint64_t i = 0; i < limit && g.building(); ++i) g.step();
}

TEST(Build, ModeNameRoundTrips) {
  ASSERT_TRUE(mode_from_string("build").has_value());
  EXPECT_EQ(*mode_from_string("build"), Mode::kBuild);
  EXPECT_STREQ(to_string(Mode::kBuild), "build");
}

TEST(Build, ScatterIsSeededInsideTheRegionsAndOnTheTable) {
  const SceneDef scene = default_scene_def();
  const auto a = build_scatter(scene, scene.tower, 24, 5);
  const auto b = build_scatter(scene, scene.tower, 24, 5);
  const auto c = build_scatter(scene, scene.tower, 24, 6);
  ASSERT_EQ(a.size(), 24u);
  EXPECT_TRUE(a[7].X_WB.isApprox(b[7].X_WB, 0.0));
  EXPECT_FALSE(a[7].X_WB.isApprox(c[7].X_WB, 1e-6));
  for (const BlockPose& p : a) {
    EXPECT_EQ(p.level, -1);
    EXPECT_NEAR(p.X_WB.translation().z(), scene.table_top_z + 0.5 * p.size.z(), 1e-12);
    bool inside = false;
    for (const auto& r : build_scatter_regions()) inside = inside || r.contains(p.X_WB.translation().head<2>());
    EXPECT_TRUE(inside) << p.X_WB.translation().transpose();
    // clear of the tower site
    EXPECT_GT((p.X_WB.translation().head<2>() - scene.pedestal_center).norm(), BuildDef{}.tower_zone);
  }
  EXPECT_THROW(build_scatter(scene, scene.tower, 25, 1), std::invalid_argument);
  // 54 blocks do not fit in the bands: they lie wherever the cup reaches the table
  const auto many = build_scatter(scene, scene.tower, 54, 1);
  ASSERT_EQ(many.size(), 54u);
  const Eigen::Vector2d base = scene.arms[1].X_WB.translation().head<2>();
  for (const BlockPose& p : many) {
    const Eigen::Vector2d c = p.X_WB.translation().head<2>();
    EXPECT_LT((c - base).norm(), 0.40) << c.transpose();
    EXPECT_GT((c - base).norm(), 0.12) << c.transpose();
    EXPECT_GT((c - scene.pedestal_center).norm(), 0.10) << c.transpose();
    EXPECT_FALSE(c.x() < 0.06 && c.y() < 0.06) << "on the pusher's side: " << c.transpose();
  }
}

TEST(Build, TwentyFourScatteredBlocksBecomeAStandingEightLevelTower) {
  Game g(default_arm_model(), default_scene_def(), build_options(4));
  ASSERT_TRUE(g.building());
  EXPECT_EQ(g.world().num_blocks(), 24u);
  EXPECT_EQ(g.rules().block_count(), 0);
  // the camera saw every block at its first look (from pixels), in the first step
  ASSERT_TRUE(g.build_progress().has_value());
  EXPECT_EQ(g.build_progress()->looks, 0);
  g.step();
  EXPECT_EQ(g.build_progress()->looks, 1);
  EXPECT_EQ(g.build_progress()->detected, 24);
  const auto busy = g.select(0);
  ASSERT_TRUE(busy.has_value());
  EXPECT_EQ(busy->code, "busy");
  ASSERT_TRUE(g.snapshot().build.has_value());
  EXPECT_EQ(g.snapshot().build->total, 24);
  EXPECT_TRUE(g.snapshot().building);

  run_build(g);
  ASSERT_FALSE(g.building()) << "the build did not finish";
  const BuildProgress p = *g.build_progress();
  ASSERT_TRUE(p.ok) << p.failure << ": " << p.reason;
  EXPECT_EQ(p.placed, 24);
  EXPECT_EQ(p.block_seconds.size(), 24u);
  // the rules now stand on the tower as built
  EXPECT_EQ(g.rules().block_count(), 24);
  EXPECT_EQ(g.rules().top_level(), 7);
  EXPECT_EQ(g.rules().highest_complete_level(), 7);
  for (uint32_t id = 0; id < 24; ++id) {
    const auto place = g.rules().slot_of(id);
    ASSERT_TRUE(place.has_value()) << "block " << id;
    const Eigen::Vector3d at = g.world().block(BlockId{id}).X_WB.translation();
    EXPECT_LT((at - g.rules().slot_pose(*place).translation()).norm(), kBuiltTol) << "block " << id;
  }
  std::map<uint32_t, Eigen::Isometry3d> poses;
  for (const BlockState& b : g.world().blocks()) poses[b.id.index] = b.X_WB;
  EXPECT_FALSE(g.rules().check_fall(poses).fallen);
  EXPECT_TRUE(g.snapshot().build->ok);
  EXPECT_FALSE(g.snapshot().building);
  // and a block below the top may now be played
  EXPECT_FALSE(g.rules().legal_blocks().empty());
}

// Seed 36995's 54 blocks: the nearest block at the 33rd pick could be
// reached only with cup rolls from which it could not be placed, and the
// build took it with one and stopped at the carry ("no IK solution from which
// the following straight moves stay clear of singularities"). Picked for the
// carry, the next block that can be placed is taken instead.
TEST(Build, APickIsMadeWithACupRollThatCanPlaceTheBlock) {
  GameOptions o = build_options(36995);
  o.build.blocks = 54;
  {
    o.build.pick_for_carry = false;
    Game g(default_arm_model(), default_scene_def(), o);
    run_build(g, 2.0 * kBuildLimit);
    const BuildProgress p = *g.build_progress();
    ASSERT_FALSE(p.ok) << "the case no longer picks a block it cannot place: this test checks nothing";
    EXPECT_EQ(p.placed, 32);
    EXPECT_NE(p.reason.find("carry the block over the tower"), std::string::npos) << p.reason;
  }
  o.build.pick_for_carry = true;
  Game g(default_arm_model(), default_scene_def(), o);
  run_build(g, 2.0 * kBuildLimit);
  ASSERT_FALSE(g.building()) << "the build did not finish";
  const BuildProgress p = *g.build_progress();
  EXPECT_TRUE(p.ok) << p.failure << ": " << p.reason;
  EXPECT_EQ(p.placed, 54);
  EXPECT_EQ(g.rules().highest_complete_level(), 17);
}

// a perception that answers what it is told, without rendering
class ToldPerception : public Perception {
 public:
  explicit ToldPerception(std::vector<BlockDetection> seen) : seen_(std::move(seen)) {}
  std::vector<BlockDetection> look(const World&) override {
    ++looks;
    return seen_;
  }
  int looks = 0;

 private:
  std::vector<BlockDetection> seen_;
};

struct BareBuild {
  ArmModel model = default_arm_model();
  SceneDef scene = default_scene_def();
  BuildDef def;
  TowerDef target = build_tower_def(scene.tower, def);
  TowerDef empty = [this] {
    TowerDef t = scene.tower;
    t.levels = 0;  // the blocks start on the table
    return t;
  }();
  World world{model, scene, empty, build_scatter(scene, scene.tower, def.blocks, 3)};
  planners::ArmSpheres pusher = planners::build_arm_spheres(model, scene.arms[0].tool);
  planners::ArmSpheres stacker = planners::build_arm_spheres(model, scene.arms[1].tool);

  std::unique_ptr<Build> build(std::vector<BlockDetection> seen, ToldPerception** told) {
    auto p = std::make_unique<ToldPerception>(std::move(seen));
    *told = p.get();
    return std::make_unique<Build>(world, pusher, stacker, TurnDef{}, def, target, 1, std::move(p));
  }
};

TEST(Build, ItSeesOnlyThroughThePerceptionItIsGiven) {
  BareBuild b;
  ToldPerception* told = nullptr;
  // blocks lie on the table, but the perception sees none
  auto build = b.build({}, &told);
  build->before_step();  // the first look
  EXPECT_EQ(told->looks, 1);
  ASSERT_TRUE(build->done());
  EXPECT_EQ(build->progress().failure, "no_block");
  EXPECT_EQ(build->progress().looks, 1);
  EXPECT_EQ(build->progress().detected, 0);
}

TEST(Build, MergedOrCutBlobsAreNotPicked) {
  BareBuild b;
  BlockDetection merged, cut;
  merged.pose = {0.3, 0.0, 0.0};
  merged.merged = true;
  cut.pose = {0.0, 0.3, 0.0};
  cut.touches_border = true;
  ToldPerception* told = nullptr;
  auto build = b.build({merged, cut}, &told);
  build->before_step();
  ASSERT_TRUE(build->done());
  EXPECT_EQ(build->progress().detected, 0);
  EXPECT_EQ(build->progress().failure, "no_block");
}

TEST(Build, BuildsWithoutAPerceptionAreRefused) {
  BareBuild b;
  EXPECT_THROW(Build(b.world, b.pusher, b.stacker, TurnDef{}, b.def, b.target, 1, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace jenga::game
