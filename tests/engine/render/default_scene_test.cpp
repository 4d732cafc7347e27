#include "engine/render/default_scene.h"

#include <gtest/gtest.h>

#include "robots/kinematics.h"
#include "robots/model_io.h"

namespace jenga {
namespace {

constexpr double kExact = 1e-12;

TEST(DefaultScene, NominalTowerLayout) {
  const Eigen::Vector3d size(0.075, 0.025, 0.015), base(0, 0, 0.06);
  const auto blocks = nominal_tower(18, size, base);
  ASSERT_EQ(blocks.size(), 54u);
  for (const BlockInput& b : blocks) {
    const int level = static_cast<int>(b.id) / 3, slot = static_cast<int>(b.id) % 3;
    EXPECT_NEAR(b.X_WB.translation().z(), 0.06 + (level + 0.5) * 0.015, kExact);
    const Eigen::Vector3d long_axis = b.X_WB.linear().col(0);
    const double offset = (slot - 1) * 0.025;
    if (level % 2 == 0) {
      EXPECT_NEAR(std::abs(long_axis.x()), 1.0, kExact);
      EXPECT_NEAR(b.X_WB.translation().y(), offset, kExact);
    } else {
      EXPECT_NEAR(std::abs(long_axis.y()), 1.0, kExact);
      EXPECT_NEAR(b.X_WB.translation().x(), offset, kExact);
    }
  }
}

TEST(DefaultScene, ReadsSceneJson) {
  const SceneInput in = default_scene_input({}, orbit_camera(OrbitView{}, 64, 48));
  EXPECT_EQ(in.blocks.size(), 54u);
  ASSERT_EQ(in.arms.size(), 2u);
  EXPECT_EQ(in.arms[0].tool, "stick");
  EXPECT_EQ(in.arms[1].tool, "suction");
  EXPECT_NEAR(in.arms[0].X_WB.translation().x(), -0.2, kExact);
  EXPECT_NEAR(in.table_size.x(), 1.2, kExact);
}

// the ready configuration keeps every arm shape clear of the tower: the
// tower's box (pedestal footprint, up to its top), grown by each shape's
// bounding radius, must not contain the shape's centre
TEST(DefaultScene, ReadyArmsClearOfTheTower) {
  constexpr double kClearance = 0.03;  // m: room left for a camera orbit that skims the tower
  SceneInput in = default_scene_input({}, orbit_camera(OrbitView{}, 64, 48));
  const double tower_top = 0.06 + 18 * 0.015;
  in.blocks.clear();
  in.pedestal = false;
  in.table_legs = false;
  const RenderScene s = build_scene(in);
  int arm_shapes = 0;
  for (const Drawable& d : s.drawables) {
    if (d.size.x() > 1.0) continue;  // the table top
    ++arm_shapes;
    const double r = 0.5 * d.size.norm();  // bounding sphere
    const Eigen::Vector3d c = d.X_WS.translation();
    const bool inside_xy = std::abs(c.x()) < 0.0375 + r + kClearance && std::abs(c.y()) < 0.0375 + r + kClearance;
    const bool inside_z = c.z() < tower_top + r + kClearance;
    EXPECT_FALSE(inside_xy && inside_z) << "shape at " << c.transpose() << " radius " << r;
  }
  EXPECT_GT(arm_shapes, 30);
}

}  // namespace
}  // namespace jenga
