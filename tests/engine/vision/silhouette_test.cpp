#include "engine/vision/silhouette.h"

#include <gtest/gtest.h>

#include <cmath>

namespace jenga {
namespace {

TEST(Silhouette, RectangleMoments) {
  // 4 x 2 rectangle centred at (3, 1) rotated by 0: covariance diag(16/12, 4/12)
  const std::vector<Eigen::Vector2d> r = {{1, 0}, {5, 0}, {5, 2}, {1, 2}};
  const PolygonMoments m = polygon_moments(r);
  EXPECT_NEAR(m.area, 8.0, 1e-12);
  EXPECT_NEAR(m.centroid.x(), 3.0, 1e-12);
  EXPECT_NEAR(m.centroid.y(), 1.0, 1e-12);
  EXPECT_NEAR(m.covariance(0, 0), 16.0 / 12.0, 1e-12);
  EXPECT_NEAR(m.covariance(1, 1), 4.0 / 12.0, 1e-12);
  EXPECT_NEAR(m.covariance(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(m.orientation(), 0.0, 1e-12);
}

TEST(Silhouette, StraightBelowIsTheTopFace) {
  const Camera cam = top_down_camera(Eigen::Vector3d::Zero(), 2.0, 1.2, 0.9, 1200);
  const FlatBlockPose pose{0.0, 0.0, 0.3};
  const auto poly = block_silhouette(cam, pose, Eigen::Vector3d(0.075, 0.025, 0.015), 0.0);
  ASSERT_EQ(poly.size(), 4u);  // the bottom face hides under the top one
  const PolygonMoments m = polygon_moments(poly);
  const double px_per_m_top = cam.fx / (2.0 - 0.015);
  EXPECT_NEAR(m.area, 0.075 * 0.025 * px_per_m_top * px_per_m_top, 1e-6);
  EXPECT_NEAR(m.centroid.x(), 600.0, 1e-9);
  EXPECT_NEAR(m.orientation(), -0.3, 1e-9);  // image y runs along -y
}

TEST(Silhouette, OffCentreBlocksShowASide) {
  const Camera cam = top_down_camera(Eigen::Vector3d::Zero(), 2.0, 1.2, 0.9, 1200);
  const auto poly = block_silhouette(cam, {0.5, 0.0, 0.0}, Eigen::Vector3d(0.075, 0.025, 0.015), 0.0);
  EXPECT_EQ(poly.size(), 6u);
  // the centroid sits nearer the image centre than the top face's centre
  const double top_u = cam.project(Eigen::Vector3d(0.5, 0, 0.015))->x();
  EXPECT_LT(polygon_moments(poly).centroid.x(), top_u);
}

TEST(Silhouette, ImageToPlaneInvertsProject) {
  const Camera cam = top_down_camera(Eigen::Vector3d::Zero(), 2.0, 1.2, 0.9, 1200);
  const Eigen::Vector3d p(0.31, -0.27, 0.015);
  const auto back = image_to_plane(cam, *cam.project(p), 0.015);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->x(), p.x(), 1e-12);
  EXPECT_NEAR(back->y(), p.y(), 1e-12);
}

}  // namespace
}  // namespace jenga
