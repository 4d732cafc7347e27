#include "planners/shortcut.h"

#include <algorithm>
#include <cmath>

namespace jenga::planners {

namespace {

// shortcuts that shorten the path by less than this are not worth a check
constexpr double kMinGain = 1e-6;  // rad

// greedy: from each kept waypoint, jump to the farthest one reachable straight
std::vector<JointVector> drop_waypoints(const std::vector<JointVector>& path, const MotionValidator& motion) {
  std::vector<JointVector> kept = {path.front()};
  size_t i = 0;
  while (i + 1 < path.size()) {
    size_t j = path.size() - 1;
    while (j > i + 1 && !motion.check_motion(path[i], path[j])) --j;
    kept.push_back(path[j]);
    i = j;
  }
  return kept;
}

}  // namespace

double segment_time(const JointVector& a, const JointVector& b, const JointVector& max_velocity,
                    const JointVector& max_acceleration) {
  // s in [0, 1] with |d_i| sdot <= v_i and |d_i| sddot <= a_i
  double v = INFINITY, acc = INFINITY;
  for (int i = 0; i < kNumJoints; ++i) {
    const double d = std::abs(b[i] - a[i]);
    if (d == 0.0) continue;
    v = std::min(v, max_velocity[i] / d);
    acc = std::min(acc, max_acceleration[i] / d);
  }
  if (!std::isfinite(v)) return 0.0;
  // triangular when the peak speed is not reached, else trapezoidal
  return v * v >= acc ? 2.0 * std::sqrt(1.0 / acc) : 1.0 / v + v / acc;
}

double path_length(const std::vector<JointVector>& path) {
  double l = 0.0;
  for (size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

std::vector<JointVector> shortcut_path(std::vector<JointVector> path, const MotionValidator& motion,
                                       const ShortcutOptions& options, std::mt19937_64& rng) {
  if (path.size() <= 2) return path;
  path = drop_waypoints(path, motion);
  const bool timed = (options.max_velocity.array() > 0).all() && (options.max_acceleration.array() > 0).all();
  const auto cost = [&](const JointVector& a, const JointVector& b) {
    return segment_time(a, b, options.max_velocity, options.max_acceleration);
  };

  // random: two points on different segments, joined straight if valid
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int it = 0; it < options.iterations && path.size() > 2; ++it) {
    const int segments = static_cast<int>(path.size()) - 1;
    std::uniform_int_distribution<int> pick(0, segments - 1);
    int sa = pick(rng), sb = pick(rng);
    const double ua = unit(rng), ub = unit(rng);
    if (sa == sb) continue;
    if (sa > sb) std::swap(sa, sb);
    const JointVector qa = path[sa] + (path[sa + 1] - path[sa]) * ua;
    const JointVector qb = path[sb] + (path[sb + 1] - path[sb]) * ub;
    if (timed) {
      // the arm stops at qa and qb on the new path, and ran through them on the old one
      double old_time = 0.0;
      for (int k = sa; k <= sb; ++k) old_time += cost(path[k], path[k + 1]);
      if (cost(path[sa], qa) + cost(qa, qb) + cost(qb, path[sb + 1]) + kMinGain >= old_time) continue;
    } else {
      // length of the part being replaced
      double old_len = (path[sa + 1] - qa).norm() + (qb - path[sb]).norm();
      for (int k = sa + 1; k < sb; ++k) old_len += (path[k + 1] - path[k]).norm();
      if ((qb - qa).norm() + kMinGain >= old_len) continue;
    }
    if (!motion.check_motion(qa, qb)) continue;
    // qa and qb lie on segments that are valid as a whole, so their parts are too
    std::vector<JointVector> next(path.begin(), path.begin() + sa + 1);
    next.push_back(qa);
    next.push_back(qb);
    next.insert(next.end(), path.begin() + sb + 1, path.end());
    path = std::move(next);
  }
  // a shortcut may have made waypoints skippable
  return timed && path.size() > 2 ? drop_waypoints(path, motion) : path;
}

}  // namespace jenga::planners
