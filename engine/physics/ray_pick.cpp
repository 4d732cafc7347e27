// Ray picking on the blocks' collision boxes (the slab method, Kay & Kajiya
// 1986), exact and independent of ODE's ray geom so it is const and cheap.
#include <cmath>
#include <limits>

#include "engine/physics/world_impl.h"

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
    double t_in = 0.0, t_out = std::numeric_limits<double>::infinity();
    int in_axis = -1;
    double in_sign = 0.0;
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {
      if (d[k] == 0.0) {
        if (std::abs(o[k]) > half[k]) miss = true;
        continue;
      }
      double t0 = (-half[k] - o[k]) / d[k], t1 = (half[k] - o[k]) / d[k];
      double sign = -1.0;  // entering through the -k face
      if (t0 > t1) {
        std::swap(t0, t1);
        sign = 1.0;
      }
      if (t0 > t_in) {
        t_in = t0;
        in_axis = k;
        in_sign = sign;
      }
      t_out = std::min(t_out, t1);
      if (t_in > t_out) miss = true;
    }
    // a ray starting inside a block does not pick it
    if (miss || in_axis < 0) continue;
    if (best && t_in >= best->distance) continue;
    RayHit hit;
    hit.block = BlockId{static_cast<uint32_t>(i)};
    hit.distance = t_in;
    hit.p_W = origin_W + t_in * d_W;
    Eigen::Vector3d n_B = Eigen::Vector3d::Zero();
    n_B[in_axis] = in_sign;
    hit.normal_W = X_WB.linear() * n_B;
    best = hit;
  }
  return best;
}

}  // namespace jenga
