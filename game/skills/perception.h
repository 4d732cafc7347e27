// What a skill that must not use ground truth sees of the world (the build
// finds its blocks so): a look at the world answers the blocks found on the
// table. The default looks through the fixed top-down camera
// (game/skills/camera_perception.h); a test may pass one that answers
// anything it likes, without rendering.
#pragma once

#include <vector>

#include "engine/physics/world.h"
#include "engine/vision/block_detector.h"

namespace jenga::game {

class Perception {
 public:
  virtual ~Perception() = default;
  // the blocks seen now, in the order the picture gives them (merged or cut
  // blobs included, flagged: the caller decides what to trust)
  virtual std::vector<BlockDetection> look(const World& world) = 0;
};

}  // namespace jenga::game
