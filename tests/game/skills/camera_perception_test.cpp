#include "game/skills/camera_perception.h"

#include <gtest/gtest.h>

#include "game/skills/build.h"
#include "robots/model_io.h"

namespace jenga::game {
namespace {

// the camera finds a lone block within about a millimetre (engine/vision's
// evaluation); twice that leaves room for the block-top plane's tolerances
constexpr double kSeenTol = 0.002;  // m

TEST(CameraPerception, SeesTheScatteredBlocksWhereTheyLie) {
  const ArmModel model = default_arm_model();
  const SceneDef scene = default_scene_def();
  BuildDef def;
  TowerDef empty = scene.tower;
  empty.levels = 0;
  const World world(model, scene, empty, build_scatter(scene, scene.tower, def.blocks, 3));
  CameraPerception camera(build_vision_config(world.scene(), build_tower_def(scene.tower, def)));
  const std::vector<BlockDetection> seen = camera.look(world);
  int trusted = 0;
  for (const BlockDetection& d : seen) {
    if (d.merged || d.touches_border) continue;
    ++trusted;
    double nearest = 1e9;
    for (const BlockState& b : world.blocks())
      nearest = std::min(nearest, (b.X_WB.translation().head<2>() - Eigen::Vector2d(d.pose.x, d.pose.y)).norm());
    EXPECT_LT(nearest, kSeenTol) << "a detection at " << d.pose.x << ", " << d.pose.y << " where no block lies";
  }
  // the scatter keeps the blocks apart: the camera sees each on its own
  EXPECT_EQ(trusted, def.blocks);
}

}  // namespace
}  // namespace jenga::game
