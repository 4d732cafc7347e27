#include "engine/render/renderer.h"

#include <gtest/gtest.h>

#include "engine/render/default_scene.h"

namespace jenga {
namespace {

// Content checks, not golden images: Mesa's output differs by version.
constexpr int kWoodMinRedMinusBlue = 30;  // maple is orange: R - B is 40..120 lit or shaded; the table is bluish
constexpr int kBackgroundTol = 3;          // levels: 8-bit rounding of the gradient
constexpr double kMinHighlightGain = 10.0; // luma levels a highlighted block must gain on average

Renderer& renderer() {
  static Renderer r;
  return r;
}

SceneInput default_input(int w = 480, int h = 360) { return default_scene_input({}, orbit_camera(OrbitView{}, w, h)); }

bool is_wood(Rgb8 c) { return int(c.r) - int(c.b) >= kWoodMinRedMinusBlue; }

double mean_luma(const Image& img, const IdImage& ids, uint32_t id) {
  double sum = 0;
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (ids.at(x, y) == id) sum += luma(img.at(x, y)), ++n;
  return n > 0 ? sum / n : 0.0;
}

TEST(Renderer, ReportsLlvmpipe) { EXPECT_FALSE(renderer().gl_renderer().empty()); }

TEST(Renderer, ProjectedBlockCentresAreWood) {
  const SceneInput in = default_input();
  const Image img = renderer().render(build_scene(in));
  ASSERT_EQ(img.width, 480);
  ASSERT_EQ(img.height, 360);
  for (const BlockInput& b : in.blocks) {
    const auto uv = in.camera.project(b.X_WB.translation());
    ASSERT_TRUE(uv);
    const Rgb8 c = img.at(static_cast<int>(uv->x()), static_cast<int>(uv->y()));
    EXPECT_TRUE(is_wood(c)) << "block " << b.id << " at " << uv->transpose() << ": " << int(c.r) << " " << int(c.g)
                            << " " << int(c.b);
  }
}

TEST(Renderer, EmptyPixelsShowTheBackgroundGradient) {
  const RenderScene scene = build_scene(default_input());
  const Image img = renderer().render(scene);
  // the top rows look over the table into the background in the default view
  for (int y : {0, 10, 30})
    for (int x : {5, 240, 474}) {
      const Color bg = background_at(scene.background, y + 0.5, img.height);
      const Rgb8 c = img.at(x, y);
      EXPECT_NEAR(c.r, 255 * bg.x(), kBackgroundTol) << x << "," << y;
      EXPECT_NEAR(c.g, 255 * bg.y(), kBackgroundTol);
      EXPECT_NEAR(c.b, 255 * bg.z(), kBackgroundTol);
    }
}

TEST(Renderer, HighlightedBlockIsBrighter) {
  SceneInput in = default_input();
  const RenderScene plain = build_scene(in);
  const IdImage ids = renderer().render_ids(plain);
  const Image before = renderer().render(plain);
  in.highlighted = {31};
  const Image after = renderer().render(build_scene(in));
  const uint32_t id = 31 + kPickBlockBase;
  EXPECT_GT(mean_luma(after, ids, id), mean_luma(before, ids, id) + kMinHighlightGain);
  // and the neighbours did not change
  const uint32_t other = 40 + kPickBlockBase;
  EXPECT_NEAR(mean_luma(after, ids, other), mean_luma(before, ids, other), 0.5);
}

TEST(Renderer, GhostArmIsTranslucent) {
  SceneInput in = default_input();
  in.blocks.clear();
  GhostArm ghost;
  ghost.arm = in.arms[0];
  ghost.arm.q[1] += 0.6;  // leaning elsewhere than the real arm
  ghost.alpha = 0.4f;
  const Image none = renderer().render(build_scene(in));
  in.ghosts = {ghost};
  const Image translucent = renderer().render(build_scene(in));
  ghost.alpha = 1.0f;
  in.ghosts = {ghost};
  const Image opaque = renderer().render(build_scene(in));
  // over the pixels the opaque ghost changes, the translucent one lies in between
  int covered = 0, between = 0;
  for (int y = 0; y < none.height; ++y)
    for (int x = 0; x < none.width; ++x) {
      const double a = luma(none.at(x, y)), t = luma(translucent.at(x, y)), o = luma(opaque.at(x, y));
      if (std::abs(o - a) < 30) continue;
      ++covered;
      const double lo = std::min(a, o), hi = std::max(a, o);
      between += (t > lo + 3 && t < hi - 3) ? 1 : 0;
    }
  ASSERT_GT(covered, 200);
  EXPECT_GT(between, covered * 8 / 10);
}

TEST(Renderer, PathOverlayIsDrawnInItsColour) {
  SceneInput in = default_input();
  Polyline path;
  path.points_W = {Eigen::Vector3d(0.15, -0.25, 0.05), Eigen::Vector3d(0.3, -0.25, 0.05), Eigen::Vector3d(0.3, -0.1, 0.05)};
  path.radius = 0.004;
  path.color = Color(0.1f, 0.9f, 0.2f);  // green: nothing else in the scene is
  in.paths = {path};
  const Image img = renderer().render(build_scene(in));
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.225, -0.25, 0.05), Eigen::Vector3d(0.3, -0.175, 0.05)}) {
    const auto uv = in.camera.project(p);
    ASSERT_TRUE(uv);
    const Rgb8 c = img.at(static_cast<int>(uv->x()), static_cast<int>(uv->y()));
    EXPECT_GT(int(c.g), int(c.r) + 60);
    EXPECT_GT(int(c.g), int(c.b) + 60);
  }
}

TEST(Renderer, IdPassNamesTheBlocks) {
  const SceneInput in = default_input();
  const IdImage ids = renderer().render_ids(build_scene(in));
  EXPECT_EQ(ids.at(2, 2), kPickNone);  // background
  const auto uv = in.camera.project(in.blocks[52].X_WB.translation() + Eigen::Vector3d(0, 0, 0.0075));  // top face
  ASSERT_TRUE(uv);
  EXPECT_EQ(ids.at(static_cast<int>(uv->x()), static_cast<int>(uv->y())), 52 + kPickBlockBase);
}

TEST(Renderer, AnySizeOnOneContext) {
  for (auto [w, h] : {std::pair{160, 120}, std::pair{1280, 720}, std::pair{333, 517}}) {
    const Image img = renderer().render(build_scene(default_input(w, h)));
    EXPECT_EQ(img.width, w);
    EXPECT_EQ(img.height, h);
  }
}

TEST(Renderer, StillAndBaselineAgreeOnWhereThingsAre) {
  Renderer still(RenderOptions::still());
  const SceneInput in = default_input();
  const RenderScene scene = build_scene(in);
  const Image a = still.render(scene);
  const Image b = still.render_baseline(scene);
  const auto uv = in.camera.project(in.blocks[25].X_WB.translation());
  ASSERT_TRUE(uv);
  EXPECT_TRUE(is_wood(a.at(static_cast<int>(uv->x()), static_cast<int>(uv->y()))));
  EXPECT_TRUE(is_wood(b.at(static_cast<int>(uv->x()), static_cast<int>(uv->y()))));
}

// The shadow map is kept while no caster moves: a frame after an arm moved
// must match what a fresh renderer draws, and moving it back must give the
// first picture again (a stale map would leave the old arm's shadow)
TEST(Renderer, ShadowMapFollowsMovedCasters) {
  SceneInput in = default_input(320, 240);
  const RenderScene before = build_scene(in);
  ASSERT_FALSE(in.arms.empty());
  in.arms[0].q[0] += 0.6;  // swing the first arm about its base
  const RenderScene moved = build_scene(in);
  Renderer r;
  const Image a = r.render(before);
  const Image b = r.render(moved);
  const Image a_again = r.render(before);
  Renderer fresh;
  const Image b_fresh = fresh.render(moved);
  EXPECT_NE(a.rgb, b.rgb);       // the arm and its shadow moved
  EXPECT_EQ(b.rgb, b_fresh.rgb);  // llvmpipe is deterministic: the same scene, the same pixels
  EXPECT_EQ(a.rgb, a_again.rgb);
}

// An unchanged scene hands back the picture in hand; an id pass in between
// uses the same read-back memory, so the picture must be drawn again
TEST(Renderer, UnchangedSceneGivesTheSamePicture) {
  const RenderScene scene = build_scene(default_input(320, 240));
  Renderer r;
  const Image first = r.render(scene);
  EXPECT_EQ(r.render(scene).rgb, first.rgb);
  r.render_ids(scene);
  EXPECT_EQ(r.render(scene).rgb, first.rgb);
  r.render_baseline(scene);
  EXPECT_EQ(r.render(scene).rgb, first.rgb);
}

TEST(Renderer, RejectsBadOptions) {
  RenderOptions o;
  o.pcf_taps = 3;
  EXPECT_THROW(Renderer{o}, std::invalid_argument);
}

}  // namespace
}  // namespace jenga
