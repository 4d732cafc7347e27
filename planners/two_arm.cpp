#include "planners/two_arm.h"

#include <algorithm>
#include <cmath>

namespace jenga::planners {

namespace {

// the largest speed of any sphere centre of the arm (m/s), from the joint speed limits
double sphere_speed_bound(const ArmSpheres& arm) {
  double v = 0.0;
  for (int i = 0; i < kNumJoints; ++i) v += arm.model->limits[i].velocity * arm.lever[i];
  return v;
}

JointVector position_at(const TimedArm& arm, double t) { return arm.trajectory->sample(t - arm.start_time).q; }

std::optional<std::array<int, 2>> overlap(const ArmSpheres& sa, const std::vector<Ball>& wa,
                                          const ArmSpheres& sb, const std::vector<Ball>& wb, double infl) {
  for (int ba = 0; ba < kNumBodies; ++ba)
    for (int bb = 0; bb < kNumBodies; ++bb) {
      const Body& A = sa.bodies[ba];
      const Body& B = sb.bodies[bb];
      for (int i = A.first; i < A.first + A.count; ++i)
        for (int j = B.first; j < B.first + B.count; ++j) {
          const double r = wa[i].r + wb[j].r + 2.0 * infl;
          if ((wa[i].c - wb[j].c).squaredNorm() < r * r) return std::array<int, 2>{ba, bb};
        }
    }
  return std::nullopt;
}

}  // namespace

std::optional<ArmConflict> first_conflict(const TimedArm& a, const TimedArm& b, double margin) {
  const double t0 = std::min(a.start_time, b.start_time);
  const double t1 = std::max(a.start_time + a.trajectory->duration(), b.start_time + b.trajectory->duration());
  // between samples each arm's spheres move at most margin / 2
  const double vmax = std::max(sphere_speed_bound(*a.spheres), sphere_speed_bound(*b.spheres));
  const double dt = 0.5 * margin / vmax;
  const int n = std::max(1, static_cast<int>(std::ceil((t1 - t0) / dt)));
  for (int k = 0; k <= n; ++k) {
    const double t = t0 + (t1 - t0) * k / n;
    const std::vector<Ball> wa = world_balls(*a.spheres, a.X_WB, position_at(a, t));
    const std::vector<Ball> wb = world_balls(*b.spheres, b.X_WB, position_at(b, t));
    if (const auto hit = overlap(*a.spheres, wa, *b.spheres, wb, 0.5 * margin)) return ArmConflict{t, (*hit)[0], (*hit)[1]};
  }
  return std::nullopt;
}

std::optional<double> earliest_safe_delay(TimedArm a, const TimedArm& b, double step, double max_delay,
                                          double margin) {
  const double nominal = a.start_time;
  for (double delay = 0.0; delay <= max_delay + 1e-9; delay += step) {
    a.start_time = nominal + delay;
    if (!first_conflict(a, b, margin)) return delay;
  }
  return std::nullopt;
}

}  // namespace jenga::planners
