#include "engine/vision/evaluation.h"

#include <gtest/gtest.h>

namespace jenga {
namespace {

BlockInput block(uint32_t id, double x, double y, double yaw) {
  BlockInput b;
  b.id = id;
  b.X_WB.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.X_WB.translation() = Eigen::Vector3d(x, y, 0.0075);
  return b;
}

BlockDetection det(double x, double y, double yaw) {
  BlockDetection d;
  d.pose = {x, y, yaw};
  return d;
}

TEST(Evaluation, YawIsModuloHalfTurn) {
  EXPECT_NEAR(yaw_error_mod_pi(0.01, M_PI - 0.01), 0.02, 1e-12);
  EXPECT_NEAR(yaw_error_mod_pi(0.3, 0.3 + M_PI), 0.0, 1e-12);
}

TEST(Evaluation, ScoresEveryTrueBlock) {
  const std::vector<BlockInput> truth = {block(0, 0.1, 0.1, 0.2), block(1, 0.3, 0.1, 1.0)};
  VisionScore s = score_detections(truth, {det(0.3005, 0.1, 1.0 + M_PI), det(0.1, 0.101, 0.21)});
  EXPECT_TRUE(s.all_found);
  EXPECT_NEAR(s.max_position_error, 0.001, 1e-12);
  // one too far
  s = score_detections(truth, {det(0.3, 0.1, 1.0), det(0.1, 0.104, 0.2)});
  EXPECT_FALSE(s.all_found);
  EXPECT_EQ(s.found, 1);
  // a merged blob never counts as found
  BlockDetection m = det(0.2, 0.1, 0.0);
  m.merged = true;
  s = score_detections(truth, {m});
  EXPECT_EQ(s.merged_blobs, 1);
  EXPECT_FALSE(s.all_found);
}

}  // namespace
}  // namespace jenga
