#include "engine/render/pick.h"

#include <algorithm>

#include "robots/geometry.h"

namespace jenga {

std::optional<BoxHit> ray_box(const Ray& ray, const BlockBox& box) {
  // the ray in the box frame, where the box is axis-aligned
  const Eigen::Matrix3d R_BW = box.X_WB.linear().transpose();
  const Eigen::Vector3d o = R_BW * (ray.origin_W - box.X_WB.translation());
  const Eigen::Vector3d d = R_BW * ray.direction_W;
  const Eigen::Vector3d half = 0.5 * box.size;
  const std::optional<SlabCrossing> c = line_box_slabs(o, d, half);
  if (!c || c->t_exit < 0.0 || c->enter_axis < 0) return std::nullopt;
  // a ray starting inside the box hits it at its origin
  const double t = std::max(c->t_enter, 0.0);
  BoxHit hit;
  hit.id = box.id;
  hit.distance = t;
  hit.point_W = ray.origin_W + t * ray.direction_W;
  Eigen::Vector3d n_B = Eigen::Vector3d::Zero();
  n_B[c->enter_axis] = c->enter_sign;
  hit.normal_W = box.X_WB.linear() * n_B;
  return hit;
}

std::optional<BoxHit> ray_pick(const Ray& ray, const std::vector<BlockBox>& boxes) {
  std::optional<BoxHit> best;
  for (const BlockBox& b : boxes) {
    const auto hit = ray_box(ray, b);
    if (hit && (!best || hit->distance < best->distance)) best = hit;
  }
  return best;
}

std::optional<BoxHit> pick_block(const Camera& camera, double u, double v, const std::vector<BlockBox>& boxes) {
  return ray_pick(camera.pixel_to_ray(u, v), boxes);
}

std::vector<BlockBox> block_boxes(const std::vector<BlockInput>& blocks) {
  std::vector<BlockBox> out;
  out.reserve(blocks.size());
  for (const BlockInput& b : blocks) out.push_back({b.id, b.X_WB, b.size});
  return out;
}

}  // namespace jenga
