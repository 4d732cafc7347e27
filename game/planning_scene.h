// The physics scene as the planner sees it (DESIGN.md: game/ adapts the
// engine's scene into the planner's obstacles): table and pedestal boxes, each
// block where physics says it is, and the other arm frozen where it stands.
#pragma once

#include <set>
#include <vector>

#include "engine/physics/world_types.h"
#include "engine/physics/scene_def.h"
#include "planners/collision_world.h"

namespace jenga::game {

// obstacle ids: blocks keep their index, the static boxes are negative
constexpr int kTableObstacle = -1;
constexpr int kPedestalObstacle = -2;

// boxes for the table, the pedestal and every block of the snapshot except `skip`
std::vector<planners::ObstacleBox> obstacle_boxes(const SceneDef& scene, const WorldSnapshot& snap,
                                                  const std::set<uint32_t>& skip = {});

// a block carried by the cup, as a capsule in the flange frame: its long axis
// between the end faces swept by the cross-section's corner radius, so the
// capsule contains the whole box
Capsule carried_block_capsule(const Eigen::Isometry3d& X_WF, const Eigen::Isometry3d& X_WB,
                              const Eigen::Vector3d& size);

}  // namespace jenga::game
