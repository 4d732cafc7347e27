// Ray picking on the blocks' collision boxes (the slab method, Kay & Kajiya
// 1986, robots/geometry.h), exact and independent of ODE's ray geom so it is
// const and cheap.
#include "engine/physics/world_impl.h"
#include "robots/geometry.h"

namespace jenga {

using namespace physics_detail;

std::optional<RayHit> World::ray_pick(const Eigen::Vector3d& origin_W,
                                      const Eigen::Vector3d& direction_W) const {
  if (!origin_W.allFinite()) throw std::invalid_argument("origin: not finite");
  if (!direction_W.allFinite() || direction_W.norm() == 0.0)
    throw std::invalid_argument("direction: must be finite and non-zero");
  const Eigen::Vector3d d_W = direction_W.normalized();
  std::optional<RayHit> best;
  for (size_t i = 0; i < impl_->blocks.size(); ++i) {
    const Block& b = impl_->blocks[i];
    const Eigen::Isometry3d X_WB = body_pose(b.body);
    const Eigen::Vector3d o = X_WB.inverse() * origin_W;
    const Eigen::Vector3d d = X_WB.linear().transpose() * d_W;
    const Eigen::Vector3d half = 0.5 * b.size;
    // a ray starting inside a block (or pointing away from it) does not pick it
    const std::optional<SlabCrossing> c = line_box_slabs(o, d, half);
    if (!c || !(c->t_enter > 0.0)) continue;
    const double t_in = c->t_enter;
    if (best && t_in >= best->distance) continue;
    RayHit hit;
    hit.block = BlockId{static_cast<uint32_t>(i)};
    hit.distance = t_in;
    hit.p_W = origin_W + t_in * d_W;
    Eigen::Vector3d n_B = Eigen::Vector3d::Zero();
    n_B[c->enter_axis] = c->enter_sign;
    hit.normal_W = X_WB.linear() * n_B;
    best = hit;
  }
  return best;
}

}  // namespace jenga
