#include "engine/vision/silhouette.h"

#include <algorithm>
#include <cmath>

namespace jenga {

double PolygonMoments::orientation() const {
  return 0.5 * std::atan2(2.0 * covariance(0, 1), covariance(0, 0) - covariance(1, 1));
}

std::vector<Eigen::Vector2d> block_silhouette(const Camera& camera, const FlatBlockPose& pose,
                                              const Eigen::Vector3d& size, double table_top_z) {
  const Eigen::Vector2d ax(std::cos(pose.yaw), std::sin(pose.yaw)), ay(-std::sin(pose.yaw), std::cos(pose.yaw));
  std::vector<Eigen::Vector2d> pts;
  for (double z : {table_top_z, table_top_z + size.z()})
    for (int sx : {-1, 1})
      for (int sy : {-1, 1}) {
        const Eigen::Vector2d p = Eigen::Vector2d(pose.x, pose.y) + 0.5 * sx * size.x() * ax + 0.5 * sy * size.y() * ay;
        if (const auto uv = camera.project(Eigen::Vector3d(p.x(), p.y(), z))) pts.push_back(*uv);
      }
  // Andrew's monotone chain
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k > 0 ? k - 1 : 0);
  return hull;
}

PolygonMoments polygon_moments(const std::vector<Eigen::Vector2d>& poly) {
  PolygonMoments m;
  double a = 0, cx = 0, cy = 0, ixx = 0, iyy = 0, ixy = 0;  // ixx = integral of x^2, ...
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % n];
    const double c = p.x() * q.y() - q.x() * p.y();
    a += c;
    cx += (p.x() + q.x()) * c;
    cy += (p.y() + q.y()) * c;
    ixx += (p.x() * p.x() + p.x() * q.x() + q.x() * q.x()) * c;
    iyy += (p.y() * p.y() + p.y() * q.y() + q.y() * q.y()) * c;
    ixy += (p.x() * q.y() + 2 * p.x() * p.y() + 2 * q.x() * q.y() + q.x() * p.y()) * c;
  }
  a *= 0.5;
  if (std::abs(a) < 1e-12) return m;
  m.area = std::abs(a);
  m.centroid = Eigen::Vector2d(cx / (6 * a), cy / (6 * a));
  m.covariance(0, 0) = ixx / (12 * a) - m.centroid.x() * m.centroid.x();
  m.covariance(1, 1) = iyy / (12 * a) - m.centroid.y() * m.centroid.y();
  m.covariance(0, 1) = m.covariance(1, 0) = ixy / (24 * a) - m.centroid.x() * m.centroid.y();
  return m;
}

std::optional<Eigen::Vector2d> image_to_plane(const Camera& camera, const Eigen::Vector2d& uv, double plane_z) {
  const Ray r = camera.pixel_to_ray(uv.x(), uv.y());
  if (std::abs(r.direction_W.z()) < 1e-12) return std::nullopt;
  const double t = (plane_z - r.origin_W.z()) / r.direction_W.z();
  if (t <= 0) return std::nullopt;
  const Eigen::Vector3d p = r.origin_W + t * r.direction_W;
  return Eigen::Vector2d(p.x(), p.y());
}

}  // namespace jenga
