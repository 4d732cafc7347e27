// The renderer's input for one simulated state: the table, the blocks where
// physics has them, the arms' simulated link bodies and the highlighted
// blocks. The one conversion from a WorldSnapshot to a SceneInput, shared by
// the live stream (web/runtime.cpp) and the video export (web/session_export.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/physics/scene_def.h"
#include "engine/physics/world_types.h"
#include "engine/render/scene_builder.h"
#include "game/motion.h"

namespace jenga::web {

SceneInput snapshot_scene_input(const WorldSnapshot& snap, const SceneDef& scene, const ArmModel& model,
                                const std::vector<uint32_t>& highlighted, const Camera& camera);

// a recorded motion frame (game/motion.h): the blocks as recorded, the arms
// drawn from their recorded joints (fk from the scene's bases)
SceneInput motion_scene_input(const game::MotionFrame& frame, const SceneDef& scene, const ArmModel& model,
                              const Camera& camera);

}  // namespace jenga::web
