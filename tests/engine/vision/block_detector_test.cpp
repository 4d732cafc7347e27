#include "engine/vision/block_detector.h"

#include <gtest/gtest.h>

#include "engine/render/renderer.h"
#include "engine/vision/evaluation.h"
#include "engine/vision/scatter.h"

namespace jenga {
namespace {

Renderer& renderer() {
  static Renderer r(RenderOptions::still());
  return r;
}

VisionScore run(int count, uint64_t seed) {
  ScatterOptions o;
  o.count = count;
  o.seed = seed;
  const auto truth = scatter_blocks(o);
  const VisionConfig cfg = default_vision_config();
  const Image img = renderer().render(build_scene(vision_scene_input(truth, cfg)));
  return score_detections(truth, detect_blocks(img, cfg));  // issue 5 targets: 2 mm, 2 degrees
}

TEST(BlockDetector, Finds24Blocks) {
  for (uint64_t seed : {1, 2, 3}) {
    const VisionScore s = run(24, seed);
    EXPECT_TRUE(s.all_found) << "seed " << seed << ": found " << s.found << ", max error "
                             << s.max_position_error * 1000 << " mm, " << s.max_yaw_error * 180 / M_PI << " deg";
  }
}

TEST(BlockDetector, Finds54Blocks) {
  for (uint64_t seed : {1, 2, 3}) {
    const VisionScore s = run(54, seed);
    EXPECT_TRUE(s.all_found) << "seed " << seed << ": found " << s.found << ", max error "
                             << s.max_position_error * 1000 << " mm, " << s.max_yaw_error * 180 / M_PI << " deg";
  }
}

TEST(BlockDetector, TouchingBlocksAreReportedMerged) {
  // two blocks side by side, long faces touching, and one alone
  std::vector<BlockInput> blocks(3);
  for (uint32_t i = 0; i < 3; ++i) blocks[i].id = i;
  blocks[0].X_WB.translation() = Eigen::Vector3d(0.3, -0.25, 0.0075);
  blocks[1].X_WB.translation() = Eigen::Vector3d(0.3, -0.225, 0.0075);
  blocks[2].X_WB.translation() = Eigen::Vector3d(-0.3, 0.25, 0.0075);
  const VisionConfig cfg = default_vision_config();
  const Image img = renderer().render(build_scene(vision_scene_input(blocks, cfg)));
  const auto dets = detect_blocks(img, cfg);
  ASSERT_EQ(dets.size(), 2u);
  int merged = 0;
  for (const BlockDetection& d : dets)
    if (d.merged) {
      ++merged;
      EXPECT_EQ(d.estimated_count, 2);
      EXPECT_NEAR(d.pose.x, 0.3, 0.005);
    } else {
      EXPECT_NEAR(d.pose.x, -0.3, 0.002);
      EXPECT_NEAR(d.pose.y, 0.25, 0.002);
    }
  EXPECT_EQ(merged, 1);
}

TEST(BlockDetector, EmptyTableFindsNothing) {
  const VisionConfig cfg = default_vision_config(800);
  const Image img = renderer().render(build_scene(vision_scene_input({}, cfg)));
  EXPECT_TRUE(detect_blocks(img, cfg).empty());
}

TEST(BlockDetector, RejectsAnImageOfAnotherSize) {
  EXPECT_THROW(detect_blocks(Image(10, 10), default_vision_config()), std::invalid_argument);
}

}  // namespace
}  // namespace jenga
