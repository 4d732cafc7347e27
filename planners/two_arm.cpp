#include "planners/two_arm.h"

#include <algorithm>
#include <cmath>

namespace jenga::planners {

namespace {

JointVector position_at(const TimedArm& arm, double t) { return arm.trajectory->sample(t - arm.start_time).q; }

// the spheres of one arm at q, with each body's bound, in the world
struct Posed {
  std::vector<Ball> balls;
  std::array<Ball, kNumBodies> bound;
};
Posed pose(const TimedArm& arm, const JointVector& q) {
  Posed p;
  p.balls = world_balls(*arm.spheres, arm.X_WB, q);
  const BodyFrames f = body_frames(*arm.spheres->model, arm.X_WB, q);
  for (int b = 0; b < kNumBodies; ++b) {
    const Body& body = arm.spheres->bodies[b];
    p.bound[b] = {f.apply(body.joints, body.bound.c), body.bound.r};
  }
  return p;
}

std::optional<std::array<int, 2>> overlap(const ArmSpheres& sa, const Posed& a, const ArmSpheres& sb, const Posed& b,
                                          double infl) {
  for (int ba = 0; ba < kNumBodies; ++ba)
    for (int bb = 0; bb < kNumBodies; ++bb) {
      const double rb = a.bound[ba].r + b.bound[bb].r + 2.0 * infl;
      if ((a.bound[ba].c - b.bound[bb].c).squaredNorm() >= rb * rb) continue;
      const Body& A = sa.bodies[ba];
      const Body& B = sb.bodies[bb];
      for (int i = A.first; i < A.first + A.count; ++i)
        for (int j = B.first; j < B.first + B.count; ++j) {
          const double r = a.balls[i].r + b.balls[j].r + 2.0 * infl;
          if ((a.balls[i].c - b.balls[j].c).squaredNorm() < r * r) return std::array<int, 2>{ba, bb};
        }
    }
  return std::nullopt;
}

}  // namespace

std::optional<ArmConflict> first_conflict(const TimedArm& a, const TimedArm& b, double margin) {
  const double t0 = std::min(a.start_time, b.start_time);
  const double t1 = std::max(a.start_time + a.trajectory->duration(), b.start_time + b.trajectory->duration());
  // between samples each arm's spheres move at most margin / 2
  const double vmax = std::max(travel_bound(*a.spheres, a.trajectory->max_speeds()),
                               travel_bound(*b.spheres, b.trajectory->max_speeds()));
  const int n = vmax > 0.0 ? std::max(1, static_cast<int>(std::ceil((t1 - t0) * vmax / (0.5 * margin)))) : 1;
  for (int k = 0; k <= n; ++k) {
    const double t = t0 + (t1 - t0) * k / n;
    const Posed pa = pose(a, position_at(a, t));
    const Posed pb = pose(b, position_at(b, t));
    if (const auto hit = overlap(*a.spheres, pa, *b.spheres, pb, 0.5 * margin)) return ArmConflict{t, (*hit)[0], (*hit)[1]};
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
