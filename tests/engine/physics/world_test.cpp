#include "engine/physics/world.h"

#include <gtest/gtest.h>

#include <chrono>

#include "robots/kinematics.h"
#include "robots/model_io.h"

namespace jenga {
namespace {

// issue 3: an untouched standard tower stays within 0.1 mm for 600 s
constexpr double kDriftLimit = 1e-4;  // m
constexpr double kTowerSeconds = 600.0;

double max_displacement(const std::vector<BlockState>& a, const std::vector<BlockState>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
    d = std::max(d, (a[i].X_WB.translation() - b[i].X_WB.translation()).norm());
  return d;
}

TEST(World, UntouchedTowerStandsStillFor600Seconds) {
  const SceneDef scene = default_scene_def();
  World world(default_arm_model(), scene, scene.tower);
  const auto start = world.blocks();
  // the tower settled at construction, and went to sleep
  EXPECT_EQ(world.awake_blocks(), 0);
  const auto t0 = std::chrono::steady_clock::now();
  world.step(static_cast<int>(kTowerSeconds / world.dt()));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double drift = max_displacement(start, world.blocks());
  RecordProperty("drift_m", std::to_string(drift));
  std::cout << "600 s: drift " << drift * 1e3 << " mm, settle " << world.settle_time()
            << " s, wall " << wall << " s (" << kTowerSeconds / wall << "x real time), awake "
            << world.awake_blocks() << "\n";
  EXPECT_LT(drift, kDriftLimit);
  EXPECT_TRUE(world.guard_events().empty());
}

TEST(World, SettlingMovesBlocksOnlyFractionsOfAMillimetre) {
  // the settle at construction: blocks sink into the contact layer and tilt
  // onto their tallest supports. Heights vary by +-0.15 mm, so a level may
  // tilt by up to 0.3 mm over 50 mm (6 mrad); the lean adds up over 18
  // levels to a few mm at the top, as in a real toleranced tower
  constexpr double kSettleLimit = 4e-3;  // m
  const SceneDef scene = default_scene_def();
  World world(default_arm_model(), scene, scene.tower);
  double d = 0.0;
  for (const BlockState& b : world.blocks())
    d = std::max(
        d, (b.X_WB.translation() - world.initial_layout()[b.id.index].X_WB.translation()).norm());
  std::cout << "settle: " << d * 1e3 << " mm in " << world.settle_time() << " s\n";
  EXPECT_LT(d, kSettleLimit);
  EXPECT_LT(world.settle_time(), scene.physics.settle_max_time);
}

TEST(World, BadInputNamesTheFieldAndBuildsNothing) {
  const SceneDef scene = default_scene_def();
  TowerDef tower = scene.tower;
  tower.height = -0.015;
  try {
    World w(default_arm_model(), scene, tower);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("tower.height"), std::string::npos) << e.what();
  }
  BlockPose below;
  below.size = {0.075, 0.025, 0.015};
  below.X_WB.translation() << 0.3, 0.0, -0.5;
  try {
    World w(default_arm_model(), scene, TowerDef{}, {below});
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("loose[0]"), std::string::npos) << e.what();
  }
  SceneDef bad_tool = scene;
  bad_tool.arms[0].tool = "hammer";
  EXPECT_THROW(World(default_arm_model(), bad_tool, TowerDef{}), SceneError);

  TowerDef small;
  small.levels = 2;
  World world(default_arm_model(), scene, small);
  EXPECT_EQ(world.num_blocks(), 6u);
  try {
    world.block(BlockId{6});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("block id 6"), std::string::npos) << e.what();
  }
  JointVector q = world.joint_state(ArmId::kPusher).q_ref;
  q[2] = std::nan("");
  EXPECT_THROW(world.command_arm(ArmId::kPusher, q, JointVector::Zero()), std::invalid_argument);
  q[2] = 100.0;  // beyond the +-2 pi limits
  EXPECT_THROW(world.command_arm(ArmId::kPusher, q, JointVector::Zero()), std::invalid_argument);
}

TEST(World, SnapshotMatchesTheBodies) {
  // link frames come from the bodies; FK of the measured joints must agree
  constexpr double kFkAgreement =
      1e-3;  // m: joint jitter ~1e-4 rad times 0.5 m reach, plus hinge slack
  const SceneDef scene = default_scene_def();
  TowerDef tower;
  tower.levels = 3;
  World world(default_arm_model(), scene, tower);
  world.step(50);
  const WorldSnapshot s = world.snapshot();
  EXPECT_EQ(s.blocks.size(), 9u);
  EXPECT_EQ(s.step, 50u);
  EXPECT_EQ(s.state_hash, world.state_hash());
  for (int a = 0; a < kNumArms; ++a) {
    const ArmSnapshot& arm = s.arms[static_cast<size_t>(a)];
    const ArmId id = static_cast<ArmId>(a);
    const Eigen::Isometry3d X_WT =
        world.base_pose(id) * fk(world.model(), arm.joints.q, world.model().tool(arm.tool).X_FT);
    EXPECT_LT((X_WT.translation() - arm.X_WT.translation()).norm(), kFkAgreement) << arm.name;
    const LinkPoses links = fk_links(world.model(), arm.joints.q);
    for (int l = 1; l <= kNumJoints; ++l) {
      const Eigen::Vector3d p_fk =
          (world.base_pose(id) * links.X_BL[static_cast<size_t>(l)]).translation();
      EXPECT_LT((p_fk - arm.X_WL[static_cast<size_t>(l)].translation()).norm(), kFkAgreement)
          << arm.name << " link " << l;
    }
  }
  EXPECT_EQ(s.arms[1].tool, "suction");
}

}  // namespace
}  // namespace jenga
