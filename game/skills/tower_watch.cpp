#include "game/skills/tower_watch.h"

#include <algorithm>
#include <cmath>

namespace jenga::game {

namespace {

// m the centre of `id` has travelled from `X_WB0`
double travelled(const World& world, uint32_t id, const Eigen::Isometry3d& X_WB0) {
  return (world.block(BlockId{id}).X_WB.translation() - X_WB0.translation()).norm();
}

}  // namespace

void TowerWatch::arm(const World& world, const std::set<uint32_t>& ignore) {
  reference_.clear();
  for (const BlockState& b : world.blocks())
    if (!ignore.count(b.id.index)) reference_[b.id.index] = b.X_WB;
}

Disturbance TowerWatch::worst(const World& world, const WatchLimits& l) const {
  Disturbance out;
  for (const auto& [id, X_WB0] : reference_) {
    const Eigen::Isometry3d X_WB = world.block(BlockId{id}).X_WB;  // (read once: every step of a turn)
    const double moved = (X_WB.translation() - X_WB0.translation()).norm();
    const double c = std::clamp(X_WB.linear().col(2).dot(X_WB0.linear().col(2)), -1.0, 1.0);
    const double tilt = std::acos(c);
    if (std::max(moved / l.moved, tilt / l.tilt) > std::max(out.moved / l.moved, out.tilt / l.tilt))
      out = {id, moved, tilt};
  }
  return out;
}

std::set<uint32_t> TowerWatch::moved_more_than(const World& world, double moved) const {
  std::set<uint32_t> out;
  for (const auto& [id, X_WB0] : reference_)
    if (travelled(world, id, X_WB0) > moved) out.insert(id);
  return out;
}

}  // namespace jenga::game
