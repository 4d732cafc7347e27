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

// A partial redraw (the same camera, some shapes changed) must give the very
// pixels of drawing the whole frame: an arm's wrist turning, a block
// highlighted, a block pushed out, both arms moving apart (two rectangles),
// an arm swinging far (the shadow map's frame moves: the whole frame), a
// path overlay (a new view key: the whole frame), then small moves again
TEST(Renderer, PartialRedrawGivesTheWholeFramesPixels) {
  SceneInput in = default_input(480, 360);
  ASSERT_GE(in.arms.size(), 2u);
  ASSERT_FALSE(in.blocks.empty());
  // two collision-sphere overlays far apart (translucent, casting nothing)
  for (const double u : {40.0, 440.0}) {  // over the table, near the bottom corners of the picture
    const Ray ray = in.camera.pixel_to_ray(u, 340.0);
    const double t = (0.05 - ray.origin_W.z()) / ray.direction_W.z();
    in.spheres.push_back(SphereOverlay{ray.origin_W + t * ray.direction_W, 0.02});
  }
  std::vector<std::pair<std::string, SceneInput>> steps;
  steps.emplace_back("start", in);
  in.arms[0].q[4] += 0.3;
  steps.emplace_back("wrist", in);
  in.highlighted.push_back(in.blocks[10].id);
  steps.emplace_back("highlight", in);
  in.blocks[10].X_WB.translation().x() += 0.02;
  steps.emplace_back("push", in);
  in.arms[0].q[3] += 0.1;
  in.arms[1].q[3] -= 0.1;
  steps.emplace_back("both arms", in);
  in.spheres[0].center_W.z() += 0.01;
  in.spheres[1].center_W.z() += 0.01;
  steps.emplace_back("spheres apart", in);
  in.arms[1].q[0] += 0.8;
  steps.emplace_back("swing", in);
  in.paths.push_back(Polyline{{Eigen::Vector3d(0.1, 0.1, 0.3), Eigen::Vector3d(0.2, 0.0, 0.4)}});
  steps.emplace_back("path", in);
  in.arms[0].q[3] += 0.1;
  steps.emplace_back("wrist again", in);
  in.blocks[20].X_WB.translation().y() -= 0.01;
  steps.emplace_back("block again", in);

  Renderer partial;
  RenderOptions whole_options;
  whole_options.partial_redraw = false;
  Renderer whole(whole_options);
  int two_rects = 0, small = 0;
  for (const auto& [name, input] : steps) {
    const RenderScene scene = build_scene(input);
    const FrameView p = partial.render_frame(scene);
    const std::vector<uint8_t> got(p.rgba, p.rgba + static_cast<size_t>(p.width) * p.height * 4);
    const RenderTimings t = partial.last_timings();
    const FrameView f = whole.render_frame(scene);
    const std::vector<uint8_t> want(f.rgba, f.rgba + static_cast<size_t>(f.width) * f.height * 4);
    EXPECT_EQ(got, want) << name << ": " << t.regions << " rectangles, " << t.redrawn << " of the frame";
    EXPECT_EQ(whole.last_timings().redrawn, 1.0) << name;
    two_rects += t.regions == 2;
    small += t.redrawn < 0.5;
    if (name == "start" || name == "path") {
      EXPECT_EQ(t.redrawn, 1.0) << name;
    }
  }
  EXPECT_GE(two_rects, 1);  // the test saw both kinds of partial frame
  EXPECT_GE(small, 3);
}

// Two views drawn in turn while an arm moves (a viewer with a camera of its
// own beside the shared view): on a canvas each, every frame after the first
// redraws only what the arm reaches and gives the whole frame's pixels; on
// one canvas, every frame is drawn whole (the canvas showed the other view)
TEST(Renderer, EachCanvasKeepsItsOwnViewBetweenFramesOfAnother) {
  SceneInput in = default_input(400, 300);
  ASSERT_FALSE(in.arms.empty());
  OrbitView other;
  other.azimuth += 0.7;
  other.distance *= 0.8;
  const Camera cams[2] = {in.camera, orbit_camera(other, 400, 300)};
  Renderer canvases, one_canvas;
  RenderOptions whole_options;
  whole_options.partial_redraw = false;
  Renderer whole(whole_options);
  int partial_frames = 0;
  for (int k = 0; k < 4; ++k) {
    in.arms[0].q[4] += 0.05;
    for (int v = 0; v < 2; ++v) {
      in.camera = cams[v];
      const RenderScene scene = build_scene(in);
      const FrameView p = canvases.render_frame(scene, 10 + v);
      const std::vector<uint8_t> got(p.rgba, p.rgba + static_cast<size_t>(p.width) * p.height * 4);
      const double redrawn = canvases.last_timings().redrawn;
      const FrameView f = whole.render_frame(scene);
      EXPECT_EQ(got, std::vector<uint8_t>(f.rgba, f.rgba + got.size())) << "frame " << k << " view " << v;
      if (k == 0) {
        EXPECT_EQ(redrawn, 1.0) << "view " << v;  // a new canvas
      } else {
        EXPECT_LT(redrawn, 0.5) << "frame " << k << " view " << v;
        ++partial_frames;
      }
      one_canvas.render_frame(scene);
      EXPECT_EQ(one_canvas.last_timings().redrawn, 1.0) << "frame " << k << " view " << v;
    }
  }
  EXPECT_EQ(partial_frames, 6);
  EXPECT_EQ(canvases.canvases(), 2u);
}

// beyond max_canvases the least recently drawn canvas is dropped (its view
// is drawn whole next time); drop_canvas frees one, unknown ids do nothing
TEST(Renderer, KeepsAtMostMaxCanvasesAndDropsTheLeastRecent) {
  RenderOptions o;
  o.max_canvases = 2;
  Renderer r(o);
  const RenderScene scene = build_scene(default_input(160, 120));
  const Image first = r.render(scene);
  r.render_frame(scene, 1);
  EXPECT_EQ(r.canvases(), 2u);     // canvas 0 (render's) and 1
  r.render_frame(scene, 2);        // drops canvas 0, the least recently drawn
  EXPECT_EQ(r.canvases(), 2u);
  r.render_frame(scene, 1);
  EXPECT_TRUE(r.last_timings().reused);  // canvas 1 was kept
  EXPECT_EQ(r.render(scene).rgb, first.rgb);  // canvas 0 drawn again (dropping 2)
  EXPECT_FALSE(r.last_timings().reused);
  r.drop_canvas(1);
  r.drop_canvas(77);
  EXPECT_EQ(r.canvases(), 1u);
}

TEST(Renderer, RejectsBadOptions) {
  RenderOptions o;
  o.pcf_taps = 3;
  EXPECT_THROW(Renderer{o}, std::invalid_argument);
  RenderOptions no_canvas;
  no_canvas.max_canvases = 0;
  EXPECT_THROW(Renderer{no_canvas}, std::invalid_argument);
}

}  // namespace
}  // namespace jenga
