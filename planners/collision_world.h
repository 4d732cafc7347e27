// What the arm may not touch: oriented boxes (table, pedestal, tower blocks)
// under a bounding-volume hierarchy, and other arms frozen at a configuration
// as spheres. The planner sees boxes and spheres only: game/ adapts the
// physics scene into them (DESIGN.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "planners/arm_spheres.h"

namespace jenga::planners {

// an oriented box: pose of its centre in the world, half extents along its axes
struct ObstacleBox {
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
  int id = -1;           // the caller's id (e.g. a block id), reported on contact
  std::string name;      // for diagnostics, e.g. "table", "block 17"
};

// another arm at a fixed configuration
struct ObstacleArm {
  const ArmSpheres* spheres = nullptr;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  JointVector q = JointVector::Zero();
  std::string name;
};

class CollisionWorld {
 public:
  CollisionWorld() = default;
  CollisionWorld(std::vector<ObstacleBox> boxes, const std::vector<ObstacleArm>& arms);

  // the index (into boxes()) of a box that the sphere (c, r) overlaps, or -1
  int first_box_hit(const Eigen::Vector3d& c, double r) const;
  // the parts of the box set the sphere (c, r) may touch: bit i for the i-th
  // big box (tested directly, e.g. the table), kTreePart when it reaches the
  // tree's root bounds; all bits past 31 big boxes. A sphere inside (c, r)
  // touches no box outside them, so a body's bound picks the parts once and
  // its spheres test only those, finding the same first hit.
  static constexpr uint32_t kTreePart = 1u << 31;
  uint32_t box_parts(const Eigen::Vector3d& c, double r) const;
  // first_box_hit among `parts` only (same order: big boxes, then the tree)
  int first_box_hit(const Eigen::Vector3d& c, double r, uint32_t parts) const;
  // (arm index, body) of another arm's sphere that (c, r) overlaps, or {-1, -1};
  // only the other arms' bodies in `groups` (a bit per body, from arm_groups)
  std::array<int, 2> first_arm_hit(const Eigen::Vector3d& c, double r, uint64_t groups = ~0ull) const;
  // the other arms' bodies whose bounds (c, r) overlaps, one bit each (all
  // bits when there are more than 64 bodies)
  uint64_t arm_groups(const Eigen::Vector3d& c, double r) const;
  // cheap broadphase: might (c, r) touch anything at all? (for the tree: its root bound)
  bool may_touch_box(const Eigen::Vector3d& c, double r) const;
  bool may_touch_arm(const Eigen::Vector3d& c, double r) const;

  const std::vector<ObstacleBox>& boxes() const { return boxes_; }
  const std::vector<ObstacleArm>& arms() const { return arms_; }

 private:
  friend struct ArmCheckerAvx2;  // the SIMD path reads the flat boxes, tree and arm spheres
  // a box in the form the test wants: world-to-box rotation, centre, half extents
  struct FlatBox {
    Eigen::Matrix3d R_OW;
    Eigen::Vector3d c;
    Eigen::Vector3d h;
    bool aligned = false;   // axes along the world's (up to order and sign): an AABB test
    Eigen::Vector3d lo, hi;  // its world bounds
  };
  // axis-aligned bounding-volume tree over the boxes; a node is a leaf when count > 0
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;  // children (inner node)
    int first = 0, count = 0;   // range in order_ (leaf)
  };
  struct ArmGroup {           // one body of another arm
    Ball bound;
    int arm = 0, body = 0;
    int first = 0, count = 0;  // range in arm_balls_
  };

  int build(int first, int count);
  bool sphere_box(const FlatBox& b, const Eigen::Vector3d& c, double r2) const;

  std::vector<ObstacleBox> boxes_;
  std::vector<FlatBox> flat_;
  // boxes much larger than the rest (the table) are tested directly: inside
  // the tree their bounds would swallow every node on their path
  std::vector<int> big_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
  std::vector<ObstacleArm> arms_;
  std::vector<ArmGroup> groups_;
  std::vector<Ball> arm_balls_;
  Ball arms_bound_;  // encloses every other-arm sphere
};

}  // namespace jenga::planners
