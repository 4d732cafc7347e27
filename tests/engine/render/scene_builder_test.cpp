#include "engine/render/scene_builder.h"

#include <gtest/gtest.h>

#include "engine/render/default_scene.h"
#include "robots/kinematics.h"
#include "robots/model_io.h"

namespace jenga {
namespace {

SceneInput small_input() {
  SceneInput in = default_scene_input({}, orbit_camera(OrbitView{}, 64, 48));
  return in;
}

size_t arm_visual_count(const ArmModel& m, const std::string& tool) {
  size_t n = 0;
  for (const auto& l : m.links) n += l.visual.size();
  return n + m.tool(tool).visual.size();
}

TEST(SceneBuilder, EveryPartIsThere) {
  const SceneInput in = small_input();
  const RenderScene s = build_scene(in);
  const ArmModel& m = default_arm_model();
  const size_t expected = 1 + 4 + 1 + in.blocks.size() + arm_visual_count(m, "stick") + arm_visual_count(m, "suction");
  EXPECT_EQ(s.drawables.size(), expected);
  int wood = 0;
  for (const Drawable& d : s.drawables)
    if (d.material.wood) {
      ++wood;
      EXPECT_GE(d.pick_id, kPickBlockBase);
      EXPECT_EQ(d.material.grain_seed, d.pick_id - kPickBlockBase);  // per-block grain
    } else {
      EXPECT_EQ(d.pick_id, kPickNone);
    }
  EXPECT_EQ(wood, 54);
  ASSERT_FALSE(s.lights.empty());
  EXPECT_TRUE(s.lights[0].casts_shadow);
}

TEST(SceneBuilder, BlocksKeepTheirPoses) {
  const SceneInput in = small_input();
  const RenderScene s = build_scene(in);
  for (const Drawable& d : s.drawables) {
    if (!d.material.wood) continue;
    const BlockInput& b = in.blocks[d.pick_id - kPickBlockBase];
    EXPECT_TRUE(d.X_WS.isApprox(b.X_WB, 1e-15));
    EXPECT_EQ(d.size, b.size);
  }
}

TEST(SceneBuilder, ArmLinksUseUrColours) {
  const RenderScene s = build_scene(small_input());
  int caps = 0, links = 0;
  for (const Drawable& d : s.drawables) {
    if (d.material.base_color == palette::kJointCap) ++caps;
    if (d.material.base_color == palette::kLink) ++links;
  }
  EXPECT_GT(caps, 10);
  EXPECT_GT(links, 10);
}

TEST(SceneBuilder, HighlightGhostsAndOverlays) {
  SceneInput in = small_input();
  in.highlighted = {7};
  GhostArm g;
  g.arm = in.arms[0];
  g.alpha = 0.3f;
  in.ghosts.push_back(g);
  in.spheres.push_back({Eigen::Vector3d(0.1, 0.1, 0.1), 0.02, {1, 0, 0}, 0.5f});
  Polyline path;
  path.points_W = {Eigen::Vector3d(0, 0, 0.4), Eigen::Vector3d(0.1, 0, 0.4)};
  in.paths.push_back(path);
  const RenderScene s = build_scene(in);
  int highlighted = 0, ghost_shapes = 0;
  for (const Drawable& d : s.drawables) {
    if (d.highlight) {
      ++highlighted;
      EXPECT_EQ(d.pick_id, 7 + kPickBlockBase);
    }
    if (d.material.alpha < 1.0f) {
      ++ghost_shapes;
      EXPECT_FALSE(d.casts_shadow);
      EXPECT_EQ(d.pick_id, kPickNone);
    }
  }
  EXPECT_EQ(highlighted, 1);
  EXPECT_EQ(ghost_shapes, static_cast<int>(arm_visual_count(default_arm_model(), "stick")) + 1);
  ASSERT_EQ(s.polylines.size(), 1u);
}

TEST(SceneBuilder, GivenLinkFramesMatchForwardKinematics) {
  // a physics snapshot hands link frames; at the same q they must draw the same arm
  SceneInput in = small_input();
  const RenderScene from_q = build_scene(in);
  const LinkPoses poses = fk_links(default_arm_model(), in.arms[0].q);
  std::array<Eigen::Isometry3d, kNumJoints + 2> frames;
  for (int i = 0; i <= kNumJoints; ++i) frames[i] = in.arms[0].X_WB * poses.X_BL[i];
  frames[kNumJoints + 1] = in.arms[0].X_WB * poses.X_BF;
  in.arms[0].frames_W = frames;
  in.arms[0].q.setConstant(1.0);  // ignored now
  const RenderScene from_frames = build_scene(in);
  ASSERT_EQ(from_q.drawables.size(), from_frames.drawables.size());
  for (size_t i = 0; i < from_q.drawables.size(); ++i)
    EXPECT_TRUE(from_q.drawables[i].X_WS.isApprox(from_frames.drawables[i].X_WS, 1e-12)) << i;
}

TEST(SceneBuilder, RejectsBadInputNamingTheField) {
  SceneInput in = small_input();
  in.blocks[3].size.x() = -1.0;
  try {
    build_scene(in);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("blocks[3].size"), std::string::npos);
  }
  in = small_input();
  in.blocks[4].id = in.blocks[5].id;
  EXPECT_THROW(build_scene(in), std::invalid_argument);
  in = small_input();
  in.arms[1].tool = "hammer";
  try {
    build_scene(in);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("arms[1].tool"), std::string::npos);
  }
  in = small_input();
  in.arms[0].q[2] = std::nan("");
  EXPECT_THROW(build_scene(in), std::invalid_argument);
}

}  // namespace
}  // namespace jenga
