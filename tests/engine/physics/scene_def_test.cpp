#include "engine/physics/scene_def.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace jenga {
namespace {

// the layouts are computed in double precision from exact inputs
constexpr double kExact = 1e-12;

// expects a SceneError whose message names `field`
template <typename F>
void expect_error_naming(F&& f, const std::string& field) {
  try {
    f();
    FAIL() << "no error, expected one naming " << field;
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(SceneDef, DefaultSceneLoads) {
  const SceneDef s = default_scene_def();
  EXPECT_EQ(s.arms.size(), 2u);
  EXPECT_EQ(s.arms[0].name, "pusher");
  EXPECT_EQ(s.arms[1].tool, "suction");
  EXPECT_EQ(s.tower.levels, 18);
  EXPECT_NEAR(s.pedestal_top_z(), 0.06, kExact);
  EXPECT_GT(s.physics.dt, 0.0);
  EXPECT_GT(s.suction.hold_force, 0.0);
}

TEST(SceneDef, NominalLayoutAlternatesCrosswise) {
  const SceneDef s = default_scene_def();
  const TowerDef t;
  const auto blocks = nominal_tower_layout(t, s);
  ASSERT_EQ(blocks.size(), 54u);
  for (const BlockPose& b : blocks) {
    EXPECT_EQ(b.id, static_cast<uint32_t>(b.level * 3 + b.slot));
    const Eigen::Vector3d long_axis = b.X_WB.linear().col(0);
    if (b.level % 2 == 0) {
      EXPECT_NEAR(std::abs(long_axis.x()), 1.0, kExact);
      EXPECT_NEAR(b.X_WB.translation().y(), (b.slot - 1) * (t.width + t.lateral_gap), kExact);
    } else {
      EXPECT_NEAR(std::abs(long_axis.y()), 1.0, kExact);
      EXPECT_NEAR(b.X_WB.translation().x(), (b.slot - 1) * (t.width + t.lateral_gap), kExact);
    }
    EXPECT_NEAR(b.X_WB.translation().z(), 0.06 + (b.level + 0.5) * t.height, kExact);
  }
}

TEST(SceneDef, TolerancedLayoutIsSeededAndNeverInterpenetrates) {
  const SceneDef s = default_scene_def();
  TowerDef t;
  const auto a = toleranced_tower_layout(t, s);
  const auto b = toleranced_tower_layout(t, s);
  t.seed = 2;
  const auto c = toleranced_tower_layout(t, s);
  bool any_differs = false;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].size, b[i].size);
    if (a[i].size != c[i].size) any_differs = true;
    EXPECT_LE(std::abs(a[i].size.z() - t.height), t.height_tolerance);
    EXPECT_LE(std::abs(a[i].size.y() - t.width), t.width_tolerance);
  }
  EXPECT_TRUE(any_differs);
  // a block's bottom is never below the top of any block of the level below
  for (size_t i = 3; i < a.size(); ++i) {
    const double bottom = a[i].X_WB.translation().z() - 0.5 * a[i].size.z();
    for (size_t j = (i / 3 - 1) * 3; j < (i / 3) * 3; ++j)
      EXPECT_GE(bottom, a[j].X_WB.translation().z() + 0.5 * a[j].size.z() - kExact);
  }
}

TEST(SceneDef, BadTowersNameTheField) {
  const SceneDef s = default_scene_def();
  TowerDef t;
  t.height = -0.01;
  expect_error_naming([&] { nominal_tower_layout(t, s); }, "tower.height");
  t = TowerDef{};
  t.width = std::numeric_limits<double>::quiet_NaN();
  expect_error_naming([&] { nominal_tower_layout(t, s); }, "tower.width");
  t = TowerDef{};
  t.length = 0.5;  // wider than the pedestal
  expect_error_naming([&] { toleranced_tower_layout(t, s); }, "tower.length");
  t = TowerDef{};
  t.levels = 100;
  expect_error_naming([&] { nominal_tower_layout(t, s); }, "tower.levels");
  t = TowerDef{};
  t.levels = -1;
  expect_error_naming([&] { nominal_tower_layout(t, s); }, "tower.levels");
  t = TowerDef{};
  t.width_tolerance = 0.001;  // larger than the lateral gap
  expect_error_naming([&] { nominal_tower_layout(t, s); }, "tower.width_tolerance");
}

TEST(SceneDef, BadSceneFilesNameTheField) {
  expect_error_naming([] { parse_scene_def("{", "x.json"); }, "not valid JSON");
  const std::string good = R"({"format": 1,
    "table": {"size": [1.2, 0.9, 0.04], "top_z": 0.0},
    "pedestal": {"size": [0.14, 0.14, 0.06], "center": [0.0, 0.0]},
    "tower": {"levels": 18},
    "arms": [{"name": "pusher", "tool": "stick", "base": {"xyz": [0,0,0], "rpy": [0,0,0]}},
             {"name": "stacker", "tool": "suction", "base": {"xyz": [0,0,0], "rpy": [0,0,0]}}]
    PHYSICS})";
  auto with = [&](const std::string& physics) {
    std::string text = good;
    text.replace(text.find("PHYSICS"), 7, physics);
    return text;
  };
  EXPECT_NO_THROW(parse_scene_def(with(""), "x.json"));
  expect_error_naming([&] { parse_scene_def(with(R"(, "physics": {"dt": -1})"), "x.json"); },
                      "physics.dt");
  expect_error_naming(
      [&] {
        parse_scene_def(with(R"(, "physics": {"contacts": {"block_block": {"mu": -1}}})"),
                        "x.json");
      },
      "physics.contacts.block_block.mu");
  std::string no_table = with("");
  no_table.replace(no_table.find("\"top_z\""), 7, "\"topz\"");
  expect_error_naming([&] { parse_scene_def(no_table, "x.json"); }, "table.top_z");
  std::string wide = with("");
  wide.replace(wide.find("[0.14, 0.14, 0.06]"), 18, "[2.0, 0.14, 0.06]");
  expect_error_naming([&] { parse_scene_def(wide, "x.json"); }, "pedestal.center");
  // the grip's compliance: 0 is a rigid grip, a negative spring is refused
  const SceneDef rigid = parse_scene_def(with(R"(, "suction": {"grip_stiffness": 0, "grip_damping": 0})"), "x.json");
  EXPECT_EQ(rigid.suction.grip_stiffness, 0.0);
  expect_error_naming([&] { parse_scene_def(with(R"(, "suction": {"grip_stiffness": -5})"), "x.json"); },
                      "suction.grip_stiffness");
}

}  // namespace
}  // namespace jenga
