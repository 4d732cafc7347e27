// The default perception (game/skills/perception.h): the fixed top-down
// camera renders the table and the blocks on it (engine/render), and the
// block detector finds them in the picture (engine/vision), never from
// ground truth beyond what the camera is shown.
#pragma once

#include <memory>

#include "engine/vision/block_detector.h"
#include "game/skills/perception.h"

namespace jenga {
class Renderer;
}

namespace jenga::game {

class CameraPerception : public Perception {
 public:
  explicit CameraPerception(const VisionConfig& vision);
  ~CameraPerception() override;
  // the first look makes the renderer: its GL context belongs to the
  // thread that makes it, so look from the stepping thread
  std::vector<BlockDetection> look(const World& world) override;

 private:
  VisionConfig vision_;
  std::unique_ptr<Renderer> renderer_;
};

}  // namespace jenga::game
