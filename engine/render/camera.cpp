#include "engine/render/camera.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace jenga {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

// the optical frame (x right, y down, z forward) to GL's eye frame (x right, y up, z back)
Eigen::Matrix4d optical_to_gl() {
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(1, 1) = -1.0;
  F(2, 2) = -1.0;
  return F;
}

}  // namespace

void Camera::validate() const {
  require(width > 0 && height > 0 && width <= kMaxCameraSide && height <= kMaxCameraSide,
          "Camera.width/height: must be 1.." + std::to_string(kMaxCameraSide) + " (got " + std::to_string(width) + "x" +
                                       std::to_string(height) + ")");
  require(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0, "Camera.fx/fy: must be positive and finite");
  require(std::isfinite(cx) && std::isfinite(cy), "Camera.cx/cy: must be finite");
  require(X_WC.matrix().allFinite(), "Camera.X_WC: must be finite");
  require(std::isfinite(near) && std::isfinite(far) && near > 0 && far > near,
          "Camera.near/far: need 0 < near < far");
}

Ray Camera::pixel_to_ray(double u, double v) const {
  const Eigen::Vector3d d_C((u - cx) / fx, (v - cy) / fy, 1.0);
  Ray r;
  r.origin_W = X_WC.translation();
  r.direction_W = (X_WC.linear() * d_C).normalized();
  return r;
}

double Camera::depth(const Eigen::Vector3d& p_W) const { return (X_WC.inverse() * p_W).z(); }

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d p_C = X_WC.inverse() * p_W;
  if (p_C.z() <= 0.0) return std::nullopt;
  return Eigen::Vector2d(fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy);
}

Eigen::Matrix4d Camera::view_gl() const { return optical_to_gl() * X_WC.inverse().matrix(); }

Eigen::Matrix4d Camera::projection_gl() const {
  // In GL eye coordinates z_e = -z_C and y_e = -y_C. Window x = (ndc_x + 1) W / 2
  // must equal u, and window y (bottom-up) = (ndc_y + 1) H / 2 must equal H - v.
  // Solving for the clip coordinates with w_c = -z_e gives the rows below.
  const double W = width, H = height;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * fx / W;
  P(0, 2) = 1.0 - 2.0 * cx / W;
  P(1, 1) = 2.0 * fy / H;
  P(1, 2) = 2.0 * cy / H - 1.0;
  P(2, 2) = -(far + near) / (far - near);
  P(2, 3) = -2.0 * far * near / (far - near);
  P(3, 2) = -1.0;
  return P;
}

Camera look_at_camera(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W, const Eigen::Vector3d& up_W,
                      double vfov, int width, int height) {
  require(eye_W.allFinite() && target_W.allFinite() && up_W.allFinite(), "look_at_camera: non-finite input");
  require(vfov > 0 && vfov < M_PI, "look_at_camera: vfov must be in (0, pi)");
  const Eigen::Vector3d z = (target_W - eye_W).normalized();  // forward
  Eigen::Vector3d x = z.cross(up_W);                          // right
  if (x.norm() < 1e-9) x = z.cross(Eigen::Vector3d::UnitY());  // looking along up: any right will do
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // down
  Camera c;
  c.width = width;
  c.height = height;
  c.fy = 0.5 * height / std::tan(0.5 * vfov);
  c.fx = c.fy;  // square pixels
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  c.X_WC.linear().col(0) = x;
  c.X_WC.linear().col(1) = y;
  c.X_WC.linear().col(2) = z;
  c.X_WC.translation() = eye_W;
  c.validate();
  return c;
}

void OrbitView::validate() const {
  require(target_W.allFinite(), "OrbitView.target: must be finite");
  require(std::isfinite(azimuth), "OrbitView.azimuth: must be finite");
  require(std::isfinite(elevation) && std::abs(elevation) < 0.5 * M_PI,
          "OrbitView.elevation: must be inside (-pi/2, pi/2)");
  require(std::isfinite(distance) && distance > 0.0, "OrbitView.distance: must be positive");
  require(std::isfinite(vfov) && vfov > 0.0 && vfov < M_PI, "OrbitView.vfov: must be inside (0, pi)");
}

Eigen::Vector3d OrbitView::eye_W() const {
  const double ce = std::cos(elevation);
  return target_W + distance * Eigen::Vector3d(ce * std::cos(azimuth), ce * std::sin(azimuth), std::sin(elevation));
}

Camera orbit_camera(const OrbitView& view, int width, int height) {
  view.validate();
  Camera c = look_at_camera(view.eye_W(), view.target_W, Eigen::Vector3d::UnitZ(), view.vfov, width, height);
  // clip planes that bracket the scene around the target: a tight near plane
  // keeps depth precision for the shadow-free blocks in front
  c.near = std::max(0.01, 0.05 * view.distance);
  c.far = view.distance + 4.0;
  return c;
}

Camera top_down_camera(const Eigen::Vector3d& centre_W, double height_above, double ground_width,
                       double ground_height, int width) {
  require(height_above > 0 && ground_width > 0 && ground_height > 0 && width > 0,
          "top_down_camera: sizes must be positive");
  Camera c;
  c.width = width;
  c.height = static_cast<int>(std::ceil(width * ground_height / ground_width));
  c.fx = c.fy = width * height_above / ground_width;  // ground_width spans the image width
  c.cx = 0.5 * c.width;
  c.cy = 0.5 * c.height;
  // optical z down (-z_W), image x along +x_W, image y along -y_W
  c.X_WC.linear() << 1, 0, 0,  //
      0, -1, 0,                //
      0, 0, -1;
  c.X_WC.translation() = centre_W + Eigen::Vector3d(0, 0, height_above);
  c.near = 0.5 * height_above;
  c.far = 2.0 * height_above;
  c.validate();
  return c;
}

}  // namespace jenga
