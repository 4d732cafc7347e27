#include "game/planning_scene.h"

#include <cmath>

namespace jenga::game {

std::vector<planners::ObstacleBox> obstacle_boxes(const SceneDef& scene, const WorldSnapshot& snap,
                                                  const std::set<uint32_t>& skip) {
  std::vector<planners::ObstacleBox> out;
  planners::ObstacleBox table;
  table.X_WO.translation() = Eigen::Vector3d(0, 0, scene.table_top_z - 0.5 * scene.table_size.z());
  table.half_extents = 0.5 * scene.table_size;
  table.id = kTableObstacle;
  table.name = "table";
  out.push_back(table);
  planners::ObstacleBox pedestal;
  pedestal.X_WO.translation() = Eigen::Vector3d(scene.pedestal_center.x(), scene.pedestal_center.y(),
                                                scene.table_top_z + 0.5 * scene.pedestal_size.z());
  pedestal.half_extents = 0.5 * scene.pedestal_size;
  pedestal.id = kPedestalObstacle;
  pedestal.name = "pedestal";
  out.push_back(pedestal);
  for (const BlockState& b : snap.blocks) {
    if (skip.count(b.id.index)) continue;
    planners::ObstacleBox box;
    box.X_WO = b.X_WB;
    box.half_extents = 0.5 * b.size;
    box.id = static_cast<int>(b.id.index);
    box.name = "block " + std::to_string(b.id.index);
    out.push_back(box);
  }
  return out;
}

Capsule carried_block_capsule(const Eigen::Isometry3d& X_WF, const Eigen::Isometry3d& X_WB,
                              const Eigen::Vector3d& size) {
  const Eigen::Isometry3d X_FB = X_WF.inverse() * X_WB;
  // every point of the box projects onto its long axis within the end faces
  // and lies within the cross-section's corner radius of that axis
  const double radius = 0.5 * std::hypot(size.y(), size.z());
  Capsule c;
  c.a = X_FB * Eigen::Vector3d(-0.5 * size.x(), 0, 0);
  c.b = X_FB * Eigen::Vector3d(0.5 * size.x(), 0, 0);
  c.radius = radius;
  return c;
}

}  // namespace jenga::game
