// Scoring the vision sensor against ground truth: each true block is paired
// with the nearest detection, and the pair's position and yaw errors are
// checked against the targets.
#pragma once

#include <vector>

#include "engine/vision/block_detector.h"

namespace jenga {

struct VisionTargets {
  double max_position_error = 0.002;          // m (issue 5)
  double max_yaw_error = 2.0 * M_PI / 180.0;  // rad, yaw modulo pi (issue 5)
};

struct DetectionMatch {
  uint32_t truth_id = 0;
  int detection = -1;  // index into the detections, -1: none
  double position_error = 0.0;  // m
  double yaw_error = 0.0;       // rad, modulo pi
  bool within_targets = false;
};

struct VisionScore {
  std::vector<DetectionMatch> matches;  // one per true block
  int found = 0;                        // matches within targets
  int merged_blobs = 0;
  int unmatched_detections = 0;  // detections no true block chose
  double max_position_error = 0.0;
  double max_yaw_error = 0.0;
  bool all_found = false;  // every block within targets, no merged or extra blobs
};

// the absolute difference of two yaws of a symmetric block (period pi)
double yaw_error_mod_pi(double a, double b);

VisionScore score_detections(const std::vector<BlockInput>& truth, const std::vector<BlockDetection>& detections,
                             const VisionTargets& targets = {});

}  // namespace jenga
