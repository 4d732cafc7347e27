// Blocks scattered flat on the table, as the seed's build mode starts
// (V.B): seeded, random yaw, never touching, inside table regions that are
// clear of the pedestal and both arm bases. Pure data, no physics.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "engine/render/scene_builder.h"

namespace jenga {

struct ScatterOptions {
  int count = 24;
  uint64_t seed = 1;  // of the std::mt19937_64 that draws every position and yaw
  // where block footprints may lie (world xy, m); empty: default_scatter_regions()
  std::vector<Eigen::AlignedBox2d> regions;
  Eigen::Vector3d block_size{0.075, 0.025, 0.015};  // lies on its largest face
  double table_top_z = 0.0;
  // clearance between footprints: 6 mm is 8 pixels of table between blocks
  // in the vision camera, so that non-touching blocks never merge in the mask
  double min_gap = 0.006;
  int max_attempts = 400000;  // rejection sampling budget
  // optionally, an annulus every footprint corner must lie in (e.g. where an
  // arm reaches the table): centre (world xy, m) and radii; max 0: none
  Eigen::Vector2d reach_center = Eigen::Vector2d::Zero();
  double reach_min = 0.0;
  double reach_max = 0.0;
  // boxes no footprint may touch (world xy, m)
  std::vector<Eigen::AlignedBox2d> keep_out;
};

// the two table quadrants away from the tower and the arm bases of
// assets/scene.json: (+x, -y) and (-x, +y), 3 cm inside the table edge and
// 10 cm from the pedestal's centre line
std::vector<Eigen::AlignedBox2d> default_scatter_regions();

// throws std::invalid_argument for bad options and std::runtime_error when
// the blocks do not fit within max_attempts draws
std::vector<BlockInput> scatter_blocks(const ScatterOptions& options);

// the yaw of a block lying flat (its x axis in the world xy plane), rad in [0, pi)
double block_yaw(const Eigen::Isometry3d& X_WB);

}  // namespace jenga
