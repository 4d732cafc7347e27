#include "engine/vision/evaluation.h"

#include <cmath>
#include <limits>

#include "engine/vision/scatter.h"

namespace jenga {

double yaw_error_mod_pi(double a, double b) {
  double d = std::fmod(std::abs(a - b), M_PI);
  return std::min(d, M_PI - d);
}

VisionScore score_detections(const std::vector<BlockInput>& truth, const std::vector<BlockDetection>& dets,
                             const VisionTargets& targets) {
  VisionScore s;
  std::vector<int> chosen(dets.size(), 0);
  for (const BlockDetection& d : dets) s.merged_blobs += d.merged ? 1 : 0;
  for (const BlockInput& t : truth) {
    DetectionMatch m;
    m.truth_id = t.id;
    const Eigen::Vector2d p = t.X_WB.translation().head<2>();
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < dets.size(); ++i) {
      const double e = (Eigen::Vector2d(dets[i].pose.x, dets[i].pose.y) - p).norm();
      if (e < best) {
        best = e;
        m.detection = static_cast<int>(i);
      }
    }
    if (m.detection >= 0) {
      const BlockDetection& d = dets[m.detection];
      chosen[m.detection]++;
      m.position_error = best;
      m.yaw_error = yaw_error_mod_pi(d.pose.yaw, block_yaw(t.X_WB));
      m.within_targets = !d.merged && !d.touches_border && m.position_error <= targets.max_position_error &&
                         m.yaw_error <= targets.max_yaw_error;
      s.max_position_error = std::max(s.max_position_error, m.position_error);
      s.max_yaw_error = std::max(s.max_yaw_error, m.yaw_error);
    }
    s.found += m.within_targets ? 1 : 0;
    s.matches.push_back(m);
  }
  bool each_once = true;
  for (int c : chosen) {
    if (c == 0) ++s.unmatched_detections;
    if (c > 1) each_once = false;
  }
  s.all_found = s.found == static_cast<int>(truth.size()) && s.merged_blobs == 0 && s.unmatched_detections == 0 &&
                each_once;
  return s;
}

}  // namespace jenga
