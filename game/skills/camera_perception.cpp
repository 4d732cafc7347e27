#include "game/skills/camera_perception.h"

#include "engine/render/renderer.h"

namespace jenga::game {

CameraPerception::CameraPerception(const VisionConfig& vision) : vision_(vision) {}

CameraPerception::~CameraPerception() = default;

std::vector<BlockDetection> CameraPerception::look(const World& world) {
  if (!renderer_) renderer_ = std::make_unique<Renderer>(RenderOptions::still());
  std::vector<BlockInput> in;
  for (const BlockState& b : world.blocks()) in.push_back({b.id.index, b.X_WB, b.size});
  const Image img = renderer_->render(build_scene(vision_scene_input(in, vision_)));
  return detect_blocks(img, vision_);
}

}  // namespace jenga::game
