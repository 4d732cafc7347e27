// The model half of the vision sensor: the image outline of a block lying
// flat at (x, y, yaw), the convex hull of its 8 projected corners, and that
// polygon's area moments. Comparing them with a blob's moments removes the
// bias of the block's visible side faces, which a top-down pinhole sees
// more of the farther a block lies from the image centre.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "engine/render/camera.h"

namespace jenga {

struct FlatBlockPose {
  double x = 0, y = 0;  // m, world
  double yaw = 0;       // rad
};

struct PolygonMoments {
  double area = 0;  // pixels^2
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // per unit area
  double orientation() const;  // of the major axis, as Blob::orientation
};

// the convex hull (counter-clockwise in image coordinates) of the block's projected corners
std::vector<Eigen::Vector2d> block_silhouette(const Camera& camera, const FlatBlockPose& pose,
                                              const Eigen::Vector3d& size, double table_top_z);

// Green's theorem moments of a simple polygon
PolygonMoments polygon_moments(const std::vector<Eigen::Vector2d>& polygon);

// where the ray through image point uv meets the plane z = plane_z (world),
// or nothing when it runs parallel or away
std::optional<Eigen::Vector2d> image_to_plane(const Camera& camera, const Eigen::Vector2d& uv, double plane_z);

}  // namespace jenga
