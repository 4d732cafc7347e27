// The one camera model shared by the renderer, picking and vision, so that
// pixel <-> ray is the same everywhere. No GL here.
//
// A pinhole with intrinsics (fx, fy, cx, cy) in pixels and a pose X_WC. The
// camera frame C is the optical one: x right, y down, z forward. Image
// coordinates (u, v) are continuous with the origin at the top-left corner of
// the top-left pixel, so pixel (i, j) (column i, row j from the top) has its
// centre at (i + 0.5, j + 0.5). The renderer's GL matrices are derived from
// these numbers (projection_gl, view_gl), never set separately.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace jenga {

struct Ray {
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitZ();  // unit length
};

// the largest image side a camera may have: an 8192 x 8192 RGBA target is
// already 256 MB, and sizes come from users (same as kMaxImageSide)
constexpr int kMaxCameraSide = 8192;

struct Camera {
  int width = 640;   // pixels
  int height = 480;  // pixels
  double fx = 500.0, fy = 500.0;  // focal lengths, pixels
  double cx = 320.0, cy = 240.0;  // principal point, pixels (image centre: width/2, height/2)
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // optical frame in the world
  double near = 0.02;  // m, clip planes of the GL projection
  double far = 20.0;   // m

  // throws std::invalid_argument naming the field for a size outside 1..kMaxCameraSide,
  // focal length or clip range, or non-finite values
  void validate() const;

  // the ray through image point (u, v); for pixel (i, j) pass (i + 0.5, j + 0.5)
  Ray pixel_to_ray(double u, double v) const;
  // the image point of p_W, or nothing when p is not in front of the camera
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_W) const;
  // depth of p_W along the optical axis (m; positive in front)
  double depth(const Eigen::Vector3d& p_W) const;

  // GL eye-from-world matrix: the optical frame turned to GL's (x right, y up, z back)
  Eigen::Matrix4d view_gl() const;
  // GL clip-from-eye matrix that puts (u, v) where project() says, with GL's
  // bottom-up window rows mapped to our top-down ones
  Eigen::Matrix4d projection_gl() const;
  Eigen::Vector3d position_W() const { return X_WC.translation(); }
};

// a camera looking from eye_W at target_W, with up_W roughly up in the image;
// vfov is the full vertical field of view (rad)
Camera look_at_camera(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W, const Eigen::Vector3d& up_W,
                      double vfov, int width, int height);

// The orbit camera of the UI: the eye on a sphere around the target.
// azimuth is measured in the world xy plane from +x towards +y, elevation up
// from the xy plane, both rad.
struct OrbitView {
  Eigen::Vector3d target_W{0.0, 0.0, 0.17};  // m: the middle of the default tower
  double azimuth = -0.85;        // rad: from the (+x, -y) side, arms left and right
  double elevation = 0.40;       // rad
  double distance = 1.1;         // m
  double vfov = 0.6981317;       // rad (40 deg)

  void validate() const;  // finite values, distance > 0, |elevation| < pi/2, 0 < vfov < pi
  Eigen::Vector3d eye_W() const;
};

Camera orbit_camera(const OrbitView& view, int width, int height);

// a camera straight down the -z axis from height above centre_W, its image x
// along world +x and image y along world -y, covering at least the given
// ground extent (m, full, at centre_W.z) with the given image width
Camera top_down_camera(const Eigen::Vector3d& centre_W, double height_above, double ground_width,
                       double ground_height, int width);

}  // namespace jenga
