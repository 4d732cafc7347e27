// The default scene as a SceneInput: table, pedestal and arm bases from
// assets/scene.json, the nominal tower on the pedestal, both arms in a ready
// configuration clear of the tower. Used by `jenga render`, the benchmark
// and the tests until the physics' WorldSnapshot feeds build_scene.
#pragma once

#include <string>

#include "engine/render/scene_builder.h"

namespace jenga {

struct DefaultSceneOptions {
  int levels = 18;  // tower levels (3 blocks each); 0: no tower
  std::string scene_file;  // empty: asset_path("scene.json")
};

// the nominal tower: level i (0 at the bottom) has its blocks' long axis
// along x when i is even and along y when odd, 3 slots side by side, block id
// = 3 * level + slot, standing on the pedestal top
std::vector<BlockInput> nominal_tower(int levels, const Eigen::Vector3d& block_size, const Eigen::Vector3d& base_W);

// the arms' ready configuration: upper arm leaning back, forearm level and
// the tool pointing down, about 0.2 m short of the tower axis (checked in
// the render tests)
JointVector ready_configuration();

// throws std::runtime_error for a missing or malformed scene file
SceneInput default_scene_input(const DefaultSceneOptions& options, const Camera& camera);

}  // namespace jenga
