#include "engine/render/pick.h"

#include <gtest/gtest.h>

#include <map>
#include <random>

#include "engine/render/default_scene.h"
#include "engine/render/renderer.h"

namespace jenga {
namespace {

constexpr double kExact = 1e-12;

TEST(RayBox, AxisAlignedHitMissAndInside) {
  BlockBox b{5, Eigen::Isometry3d::Identity(), Eigen::Vector3d(2, 2, 2)};
  Ray r{Eigen::Vector3d(-5, 0, 0), Eigen::Vector3d::UnitX()};
  auto hit = ray_box(r, b);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->id, 5u);
  EXPECT_NEAR(hit->distance, 4.0, kExact);
  EXPECT_TRUE(hit->normal_W.isApprox(-Eigen::Vector3d::UnitX()));
  r.origin_W = Eigen::Vector3d(-5, 1.5, 0);
  EXPECT_FALSE(ray_box(r, b));
  r.origin_W = Eigen::Vector3d(5, 0, 0);  // pointing away
  EXPECT_FALSE(ray_box(r, b));
  r.origin_W = Eigen::Vector3d::Zero();  // inside: hit at the origin
  hit = ray_box(r, b);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->distance, 0.0, kExact);
}

TEST(RayBox, RotatedBoxAndNearestOfMany) {
  BlockBox a{1, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.075, 0.025, 0.015)};
  a.X_WB.linear() = Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // rotated: long along y, so a ray along x at y = 0.03 hits it
  const Ray r{Eigen::Vector3d(-1, 0.03, 0), Eigen::Vector3d::UnitX()};
  auto hit = ray_box(r, a);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->point_W.x(), -0.0125, kExact);
  BlockBox b = a;
  b.id = 2;
  b.X_WB.translation().x() = -0.5;
  hit = ray_pick(r, {a, b});
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->id, 2u);  // the nearer one
}

// For every block seen in a view, the pixel of its visible region nearest
// that region's centroid (its drawn centre) picks that very block; and over
// all block pixels, the exact ray pick and the rasteriser agree.
void check_view(Renderer& renderer, const OrbitView& view, const char* name) {
  constexpr int kMinVisiblePixels = 4;        // a sliver smaller than this is not clickable
  constexpr double kMinPixelAgreement = 0.995;  // the rest: pixel centres within round-off of an edge
  const Camera cam = orbit_camera(view, 480, 360);
  const SceneInput in = default_scene_input({}, cam);
  const IdImage ids = renderer.render_ids(build_scene(in));
  const std::vector<BlockBox> boxes = block_boxes(in.blocks);

  struct Acc {
    double su = 0, sv = 0;
    int n = 0;
  };
  std::map<uint32_t, Acc> seen;
  int agree = 0, block_pixels = 0;
  for (int y = 0; y < ids.height; ++y)
    for (int x = 0; x < ids.width; ++x) {
      const uint32_t id = ids.at(x, y);
      if (id < kPickBlockBase) continue;
      auto& a = seen[id - kPickBlockBase];
      a.su += x + 0.5;
      a.sv += y + 0.5;
      ++a.n;
      ++block_pixels;
      const auto hit = pick_block(cam, x + 0.5, y + 0.5, boxes);
      agree += (hit && hit->id == id - kPickBlockBase) ? 1 : 0;
    }
  ASSERT_GT(seen.size(), 5u) << name;
  EXPECT_GE(static_cast<double>(agree) / block_pixels, kMinPixelAgreement) << name;
  for (const auto& [block, a] : seen) {
    if (a.n < kMinVisiblePixels) continue;
    const double cu = a.su / a.n, cv = a.sv / a.n;
    int best_x = -1, best_y = -1;
    double best = 1e18;
    for (int y = 0; y < ids.height; ++y)
      for (int x = 0; x < ids.width; ++x)
        if (ids.at(x, y) == block + kPickBlockBase) {
          const double d = (x + 0.5 - cu) * (x + 0.5 - cu) + (y + 0.5 - cv) * (y + 0.5 - cv);
          if (d < best) best = d, best_x = x, best_y = y;
        }
    const auto hit = pick_block(cam, best_x + 0.5, best_y + 0.5, boxes);
    ASSERT_TRUE(hit) << name << ": block " << block;
    EXPECT_EQ(hit->id, block) << name << ": drawn centre (" << best_x << ", " << best_y << ")";
  }
}

TEST(Pick, AgreesWithTheRenderInTheDefaultView) {
  Renderer renderer;
  check_view(renderer, OrbitView{}, "default view");
}

TEST(Pick, AgreesWithTheRenderInSeededViews) {
  Renderer renderer;
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> az(-M_PI, M_PI), el(0.1, 1.3), dist(0.5, 1.6);
  for (int i = 0; i < 5; ++i) {
    OrbitView v;
    v.azimuth = az(rng);
    v.elevation = el(rng);
    v.distance = dist(rng);
    check_view(renderer, v, ("seeded view " + std::to_string(i)).c_str());
  }
}

}  // namespace
}  // namespace jenga
