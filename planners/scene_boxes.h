// The nominal game scene as planner obstacles, for tests, benchmarks and the
// command line: the same numbers as assets/scene.json (table top at z = 0, a
// pedestal under the tower, 75 x 25 x 15 mm blocks, even levels long along
// world x). Pure geometry, no file access. The game builds its obstacles from
// the live physics instead, where blocks have slid.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "planners/collision_world.h"

namespace jenga::planners {

struct SceneBoxesDef {
  Eigen::Vector3d table_size{1.2, 0.9, 0.04};
  double table_top_z = 0.0;
  Eigen::Vector3d pedestal_size{0.14, 0.14, 0.06};
  Eigen::Vector2d tower_xy{0.0, 0.0};
  int levels = 18;
  Eigen::Vector3d block{0.075, 0.025, 0.015};  // length, width, height
};

inline ObstacleBox make_box(const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double yaw, int id,
                            std::string name) {
  ObstacleBox b;
  b.X_WO.translation() = centre;
  b.X_WO.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.half_extents = 0.5 * size;
  b.id = id;
  b.name = std::move(name);
  return b;
}

// the centre and yaw of block `slot` (0..2) of `level` in the nominal tower
inline ObstacleBox tower_block(const SceneBoxesDef& d, int level, int slot) {
  const double z = d.table_top_z + d.pedestal_size.z() + (level + 0.5) * d.block.z();
  const double off = (slot - 1) * d.block.y();
  const bool along_x = level % 2 == 0;
  const Eigen::Vector3d c(d.tower_xy.x() + (along_x ? 0.0 : off), d.tower_xy.y() + (along_x ? off : 0.0), z);
  const int id = 3 * level + slot;
  return make_box(c, d.block, along_x ? 0.0 : M_PI / 2, id, "block " + std::to_string(id));
}

inline std::vector<ObstacleBox> scene_boxes(const SceneBoxesDef& d = {}) {
  std::vector<ObstacleBox> out;
  out.push_back(make_box({0, 0, d.table_top_z - 0.5 * d.table_size.z()}, d.table_size, 0.0, -1, "table"));
  out.push_back(make_box({d.tower_xy.x(), d.tower_xy.y(), d.table_top_z + 0.5 * d.pedestal_size.z()},
                         d.pedestal_size, 0.0, -2, "pedestal"));
  for (int level = 0; level < d.levels; ++level)
    for (int slot = 0; slot < 3; ++slot) out.push_back(tower_block(d, level, slot));
  return out;
}

// arm bases of assets/scene.json: the pusher at (-0.2, -0.2) facing the tower
// (yaw -135 deg), the stacker at (0.2, 0.2) (yaw 45 deg)
inline Eigen::Isometry3d pusher_base() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(-0.2, -0.2, 0.0);
  X.linear() = Eigen::AngleAxisd(-3 * M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}
inline Eigen::Isometry3d stacker_base() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.2, 0.2, 0.0);
  X.linear() = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

}  // namespace jenga::planners
