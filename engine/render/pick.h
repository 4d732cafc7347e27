// Picking: image pixel -> camera ray -> the nearest block box it enters.
// An exact slab test against the same oriented boxes the renderer draws, so
// a click lands on the block that is seen there. The physics' ray pick can
// replace the box list later; the camera half stays.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "engine/render/camera.h"
#include "engine/render/scene_builder.h"

namespace jenga {

// an oriented box: centre and axes in X_WB, full extents in size
struct BlockBox {
  uint32_t id = 0;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
};

// (named apart from the physics' RayHit so both headers can meet in one file)
struct BoxHit {
  uint32_t id = 0;
  double distance = 0.0;  // m along the ray
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  // outward normal of the face entered
};

// entry distance of the ray into the box, if it hits in front of its origin
// (Kay & Kajiya slabs, in the box frame)
std::optional<BoxHit> ray_box(const Ray& ray, const BlockBox& box);

// the nearest box hit by the ray, or nothing
std::optional<BoxHit> ray_pick(const Ray& ray, const std::vector<BlockBox>& boxes);

// the block under image point (u, v) (pixel centres at +0.5)
std::optional<BoxHit> pick_block(const Camera& camera, double u, double v, const std::vector<BlockBox>& boxes);

// the boxes of a scene input's blocks
std::vector<BlockBox> block_boxes(const std::vector<BlockInput>& blocks);

}  // namespace jenga
