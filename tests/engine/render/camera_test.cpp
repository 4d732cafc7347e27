#include "engine/render/camera.h"

#include <gtest/gtest.h>

#include <random>

namespace jenga {
namespace {

constexpr double kPixelTol = 1e-7;  // pixels: double round-off through a 4x4 chain
constexpr double kRayTol = 1e-9;    // m: distance of a point from the ray built through its image

std::vector<Eigen::Vector3d> sample_points(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 50; ++i) pts.emplace_back(u(rng), u(rng), 0.3 + u(rng));
  return pts;
}

TEST(Camera, OrbitLooksAtTheTarget) {
  OrbitView v;
  const Camera c = orbit_camera(v, 640, 480);
  const auto uv = c.project(v.target_W);
  ASSERT_TRUE(uv);
  EXPECT_NEAR(uv->x(), 320.0, kPixelTol);
  EXPECT_NEAR(uv->y(), 240.0, kPixelTol);
  EXPECT_NEAR((c.position_W() - v.target_W).norm(), v.distance, 1e-12);
  // world up is image up: a point above the target is higher in the picture (smaller v)
  EXPECT_LT(c.project(v.target_W + Eigen::Vector3d(0, 0, 0.1))->y(), 240.0);
}

TEST(Camera, RayThroughProjectionContainsThePoint) {
  const Camera c = orbit_camera(OrbitView{}, 800, 600);
  for (const auto& p : sample_points(3)) {
    const auto uv = c.project(p);
    ASSERT_TRUE(uv);
    const Ray r = c.pixel_to_ray(uv->x(), uv->y());
    EXPECT_NEAR(r.direction_W.norm(), 1.0, 1e-12);
    const Eigen::Vector3d d = p - r.origin_W;
    EXPECT_LT((d - d.dot(r.direction_W) * r.direction_W).norm(), kRayTol);
  }
}

TEST(Camera, GlMatricesPutPointsWhereProjectSays) {
  Camera c = orbit_camera(OrbitView{}, 640, 360);
  c.cx = 300.25;  // an off-centre principal point must survive too
  c.cy = 190.5;
  const Eigen::Matrix4d PV = c.projection_gl() * c.view_gl();
  for (const auto& p : sample_points(5)) {
    const Eigen::Vector4d clip = PV * p.homogeneous();
    const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
    // GL window coordinates: x from the left, y from the bottom
    const double u = (ndc.x() + 1.0) * 0.5 * c.width;
    const double v = c.height - (ndc.y() + 1.0) * 0.5 * c.height;
    const auto uv = c.project(p);
    ASSERT_TRUE(uv);
    EXPECT_NEAR(u, uv->x(), kPixelTol);
    EXPECT_NEAR(v, uv->y(), kPixelTol);
    EXPECT_GT(ndc.z(), -1.0);  // inside the clip range
    EXPECT_LT(ndc.z(), 1.0);
  }
}

TEST(Camera, TopDownAxes) {
  const Camera c = top_down_camera(Eigen::Vector3d(0.1, 0.2, 0.0), 2.0, 1.2, 0.9, 1200);
  EXPECT_EQ(c.height, 900);
  const auto o = *c.project(Eigen::Vector3d(0.1, 0.2, 0.0));
  EXPECT_NEAR(o.x(), 600.0, kPixelTol);
  EXPECT_NEAR(o.y(), 450.0, kPixelTol);
  EXPECT_GT(c.project(Eigen::Vector3d(0.2, 0.2, 0.0))->x(), o.x());  // +x right
  EXPECT_LT(c.project(Eigen::Vector3d(0.1, 0.3, 0.0))->y(), o.y());  // +y up the image
  // the ground width spans the image width
  EXPECT_NEAR(c.project(Eigen::Vector3d(0.7, 0.2, 0.0))->x(), 1200.0, 1e-6);
}

TEST(Camera, BehindIsNotProjected) {
  const Camera c = orbit_camera(OrbitView{}, 64, 48);
  const Eigen::Vector3d behind = c.position_W() + (c.position_W() - OrbitView{}.target_W);
  EXPECT_FALSE(c.project(behind));
}

TEST(Camera, RejectsBadValues) {
  Camera c;
  c.width = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.width = kMaxCameraSide + 1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  OrbitView v;
  v.elevation = 2.0;
  EXPECT_THROW(orbit_camera(v, 64, 48), std::invalid_argument);
  v = OrbitView{};
  v.distance = std::nan("");
  EXPECT_THROW(orbit_camera(v, 64, 48), std::invalid_argument);
}

}  // namespace
}  // namespace jenga
