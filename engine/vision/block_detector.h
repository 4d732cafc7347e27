// The seed's vision sensor (V.B a, V.C.1): a fixed top-down camera over the
// table; from its rendered picture alone, every block lying flat is found
// and turned into a world pose (x, y, yaw) on the block-top plane through the
// shared camera model. Touching blocks come out as one blob flagged merged,
// never as a silently wrong pose.
#pragma once

#include <vector>

#include "engine/imaging/image.h"
#include "engine/render/scene_builder.h"
#include "engine/vision/segmentation.h"
#include "engine/vision/silhouette.h"

namespace jenga {

struct VisionConfig {
  Camera camera;  // the fixed top-down camera
  double table_top_z = 0.0;
  Eigen::Vector3d block_size{0.075, 0.025, 0.015};
  WoodThreshold threshold;
  // blobs under this fraction of one block's silhouette are specks, not blocks
  double min_area_fraction = 0.3;
  // a blob this much larger than one block's silhouette holds several blocks:
  // a lone block's blob matches its silhouette within a few per cent
  double merged_area_ratio = 1.3;
  int refine_iterations = 8;  // silhouette fits; each shrinks the error about tenfold
};

// the camera 2 m above the table centre looking straight down, seeing the
// whole table top (1.2 x 0.9 m) at about 0.76 mm a pixel
VisionConfig default_vision_config(int width = 1600);

struct BlockDetection {
  FlatBlockPose pose;  // world, on the table; yaw in [0, pi)
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  double area_px = 0.0;           // the blob's
  double expected_area_px = 0.0;  // one block's silhouette at the pose found
  bool merged = false;            // several touching blocks: the pose is only their blob's centre
  int estimated_count = 1;        // blocks in the blob, by area
  bool touches_border = false;    // cut by the image edge: the pose is not trusted
};

std::vector<BlockDetection> detect_blocks(const Image& image, const VisionConfig& config);

// what the sensor looks at: the table top and the scattered blocks, nothing
// else (no legs, pedestal, tower or arms; the scatter regions keep clear of them)
SceneInput vision_scene_input(const std::vector<BlockInput>& blocks, const VisionConfig& config);

}  // namespace jenga
