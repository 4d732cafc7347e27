// Contacts as a player feels them: the stick pushing a block out of the
// tower (issue 3's push targets), and touches waking a sleeping tower.
#include <gtest/gtest.h>

#include <iostream>

#include "engine/physics/world.h"
#include "robots/model_io.h"
#include "tests/engine/physics/arm_driver.h"

namespace jenga {
namespace {

using testing::ArmDriver;
using testing::tool_pose_W;

constexpr int kPushLevel = 9;
constexpr double kPushDistance = 0.040;  // m the block is pushed out
constexpr double kPushSpeed = 0.020;     // m/s
constexpr double kStandoff = 0.005;      // m between stick tip and block face at the start
// issue 3: no other block moves more than this during the push
constexpr double kOthersLimit = 1e-3;  // m
// the pushed block follows the stick to within its tip radius and the contact give
constexpr double kPushedTolerance = 3e-3;  // m
// a height margin that makes a block clearly loose (or tight): a third of the
// tolerance band, well above the contact layer (0.05 mm)
constexpr double kHeightMargin = 1e-4;  // m

// a seed whose level-9 middle block is shorter (loose) or taller (tight)
// than both edge blocks of its level by the margin
uint64_t find_seed(const SceneDef& scene, bool loose) {
  for (uint64_t seed = 1; seed < 1000; ++seed) {
    TowerDef t = scene.tower;
    t.seed = seed;
    const auto layout = toleranced_tower_layout(t, scene);
    const double h0 = layout[kPushLevel * 3 + 0].size.z(), h1 = layout[kPushLevel * 3 + 1].size.z(),
                 h2 = layout[kPushLevel * 3 + 2].size.z();
    if (loose && h1 < std::min(h0, h2) - kHeightMargin) return seed;
    if (!loose && h1 > std::max(h0, h2) + kHeightMargin) return seed;
  }
  return 0;
}

// a block's long axis, signed to point along +y (away from the pusher)
Eigen::Vector3d toward_plus_y(const Eigen::Vector3d& a) {
  return a.y() > 0 ? a : Eigen::Vector3d(-a);
}

struct PushResult {
  bool reached = false;
  double pushed = 0.0;      // m, the middle block's travel
  double others_max = 0.0;  // m, the largest travel of any other block
  double peak_force = 0.0;  // N, on the stick
  double mean_force = 0.0;  // N, over the push
  uint32_t worst = 0;       // the other block that moved most
  double wall = 0.0;        // s
  double sim = 0.0;         // s
};

PushResult push_middle_block(uint64_t seed, const SceneDef& scene = default_scene_def(), int levels = 0,
                             std::vector<BlockState>* after = nullptr) {
  TowerDef tower = scene.tower;
  tower.seed = seed;
  if (levels > 0) tower.levels = levels;
  World world(default_arm_model(), scene, tower);
  const auto start = world.blocks();
  const BlockId target{kPushLevel * 3 + 1};
  const BlockState b = world.block(target);
  // odd levels lie along world y; push from the pusher's side (-y) along +y
  const Eigen::Vector3d axis = toward_plus_y(b.X_WB.linear().col(0));
  const Eigen::Vector3d face = b.X_WB.translation() - 0.5 * b.size.x() * axis;

  ArmDriver driver(world, ArmId::kPusher);
  PushResult r;
  const auto t0 = std::chrono::steady_clock::now();
  // the roll of the stick about its axis is free: take one the IK reaches
  // (the home pose's roll first: x along -x)
  for (const Eigen::Vector3d& hint :
       {Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 1)}) {
    const auto pre = tool_pose_W(face - kStandoff * axis, axis, hint);
    const auto away = tool_pose_W(face - 0.08 * axis + Eigen::Vector3d(0, 0, 0.03), axis, hint);
    if (driver.solve(away, world.joint_state(ArmId::kPusher).q_ref) && driver.line_to(away, 1.5) &&
        driver.line_to(pre, 1.0)) {
      r.reached = true;
      driver.hold(0.2);
      // the tool frame sits at the end of the rod's axis; its round cap reaches
      // one radius further
      const double cap = world.model().tool("stick").collision.back().radius;
      const auto goal = tool_pose_W(face + (kPushDistance - cap) * axis, axis, hint);
      int n = 0;
      const bool ok = driver.line_to(
          goal, (kPushDistance + kStandoff - cap) / kPushSpeed,
          [&] {
            const double f = world.tool_force(ArmId::kPusher).norm();
            r.peak_force = std::max(r.peak_force, f);
            r.mean_force += f;
            ++n;
          },
          true);
      r.mean_force /= std::max(1, n);
      r.reached = ok;
      break;
    }
  }
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.sim = world.time();
  if (after) {
    driver.hold(0.5);  // what moves once the push is over
    *after = world.blocks();
  }
  for (const BlockState& s : world.blocks()) {
    const double d = (s.X_WB.translation() - start[s.id.index].X_WB.translation()).norm();
    if (s.id == target) {
      r.pushed = d;
    } else if (d > r.others_max) {
      r.others_max = d;
      r.worst = s.id.index;
    }
  }
  return r;
}

TEST(Contacts, StickPushesALooseMiddleBlockOutAndTheTowerStands) {
  const SceneDef scene = default_scene_def();
  const uint64_t loose_seed = find_seed(scene, true);
  const uint64_t tight_seed = find_seed(scene, false);
  ASSERT_NE(loose_seed, 0u);
  ASSERT_NE(tight_seed, 0u);
  const PushResult loose = push_middle_block(loose_seed);
  std::cout << "loose (seed " << loose_seed << "): pushed " << loose.pushed * 1e3
            << " mm, others max " << loose.others_max * 1e3 << " mm (block " << loose.worst
            << "), stick force peak " << loose.peak_force << " N mean " << loose.mean_force
            << " N, " << loose.sim / loose.wall << "x real time\n";
  ASSERT_TRUE(loose.reached);
  EXPECT_NEAR(loose.pushed, kPushDistance, kPushedTolerance);
  EXPECT_LT(loose.others_max, kOthersLimit);

  const PushResult tight = push_middle_block(tight_seed);
  std::cout << "load-bearing (seed " << tight_seed << "): pushed " << tight.pushed * 1e3
            << " mm, others max " << tight.others_max * 1e3 << " mm, stick force peak "
            << tight.peak_force << " N mean " << tight.mean_force << " N\n";
  ASSERT_TRUE(tight.reached);
  // a block under load needs clearly more force: friction of the tower's
  // weight above against that of one block's weight
  constexpr double kClearlyLarger = 2.0;
  EXPECT_GT(tight.mean_force, kClearlyLarger * loose.mean_force);
}

TEST(Contacts, ASleepingBlockWhoseSupportIsPushedFromUnderItComesDownOntoWhatIsLeft) {
  // level 9's middle block stands taller than its edge blocks, so the top
  // level (10) rests on it alone. The push slides it 40 mm along its axis
  // from under the top block on the pusher's side, which must come down onto
  // the edge blocks. With no wake ring the top blocks sleep through the push
  // (the slow block under them takes them for ground): only the lost contact
  // can wake it, else it would hang in the air until something woke it
  SceneDef scene = default_scene_def();
  scene.physics.wake_ring = 0;
  const uint64_t seed = find_seed(scene, false);
  ASSERT_NE(seed, 0u);
  constexpr int kLevels = kPushLevel + 2;
  TowerDef tower = scene.tower;
  tower.seed = seed;
  tower.levels = kLevels;
  const auto layout = toleranced_tower_layout(tower, scene);
  const double step = layout[kPushLevel * 3 + 1].size.z() -
                      std::max(layout[kPushLevel * 3 + 0].size.z(), layout[kPushLevel * 3 + 2].size.z());
  ASSERT_GT(step, kHeightMargin);
  World settled(default_arm_model(), scene, tower);
  const auto start = settled.blocks();
  std::vector<BlockState> after;
  const PushResult r = push_middle_block(seed, scene, kLevels, &after);
  ASSERT_TRUE(r.reached);
  ASSERT_NEAR(r.pushed, kPushDistance, kPushedTolerance);
  // the top block the middle left: the one on the pusher's side (-y)
  uint32_t left = 0;
  double y_min = 1e9;
  for (int slot = 0; slot < 3; ++slot) {
    const uint32_t id = (kLevels - 1) * 3 + static_cast<uint32_t>(slot);
    if (start[id].X_WB.translation().y() < y_min) {
      y_min = start[id].X_WB.translation().y();
      left = id;
    }
  }
  const double drop = start[left].X_WB.translation().z() - after[left].X_WB.translation().z();
  std::cout << "middle " << step * 1e3 << " mm taller than its edges: the top block " << left
            << " came down " << drop * 1e3 << " mm\n";
  EXPECT_GT(drop, 0.5 * step);
}

TEST(Contacts, AnArmTouchWakesTheSleepingTower) {
  const SceneDef scene = default_scene_def();
  TowerDef tower = scene.tower;
  tower.levels = 4;
  World world(default_arm_model(), scene, tower);
  ASSERT_EQ(world.awake_blocks(), 0);
  ArmDriver driver(world, ArmId::kPusher);
  const BlockState b = world.block(BlockId{3 * 3 + 1});  // top level, middle: lies along y
  const Eigen::Vector3d axis = toward_plus_y(b.X_WB.linear().col(0));
  const Eigen::Vector3d face = b.X_WB.translation() - 0.5 * b.size.x() * axis;
  bool touched = false;
  for (const Eigen::Vector3d& hint : {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 1)}) {
    if (!driver.solve(tool_pose_W(face + 0.01 * axis, axis, hint),
                      world.joint_state(ArmId::kPusher).q_ref))
      continue;
    ASSERT_TRUE(driver.line_to(
        tool_pose_W(face - 0.06 * axis + Eigen::Vector3d(0, 0, 0.03), axis, hint), 1.0));
    ASSERT_TRUE(driver.line_to(tool_pose_W(face - 0.01 * axis, axis, hint), 0.5));
    EXPECT_EQ(world.awake_blocks(), 0);  // nothing touched yet
    ASSERT_TRUE(driver.line_to(tool_pose_W(face + 0.01 * axis, axis, hint), 1.0, [&] {
      for (const Touch& t : world.touches(b.id))
        if (t.other == TouchKind::kTool) touched = true;
    }));
    break;
  }
  EXPECT_TRUE(touched);
  EXPECT_GT(world.awake_blocks(), 0);
  EXPECT_GT((world.block(b.id).X_WB.translation() - b.X_WB.translation()).norm(), 0.005);
}

}  // namespace
}  // namespace jenga
