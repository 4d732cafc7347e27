#include "planners/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace jenga::planners {

namespace {

// a joint delta smaller than this does not constrain a segment's timing
constexpr double kTinyDelta = 1e-12;  // rad

// one trapezoidal profile over a distance `length` with peak speed v and
// acceleration a: knots (t, s, sdot) at start, end of ramp up, start of ramp down, end
struct Profile {
  std::vector<std::array<double, 3>> knots;
};

Profile trapezoid(double length, double v, double a) {
  Profile p;
  p.knots.push_back({0.0, 0.0, 0.0});
  if (v * v / a >= length) {
    // triangular: accelerate to the midpoint, then brake
    const double ta = std::sqrt(length / a);
    p.knots.push_back({ta, 0.5 * length, a * ta});
    p.knots.push_back({2.0 * ta, length, 0.0});
  } else {
    const double ta = v / a;
    const double sa = 0.5 * v * ta;
    const double tc = (length - 2.0 * sa) / v;
    p.knots.push_back({ta, sa, v});
    p.knots.push_back({ta + tc, length - sa, v});
    p.knots.push_back({2.0 * ta + tc, length, 0.0});
  }
  return p;
}

// cubic Hermite basis on one piece, s in [0, 1], h the piece duration
TrajectorySample hermite(const TrajectoryKnot& k0, const TrajectoryKnot& k1, double t) {
  const double h = k1.t - k0.t;
  const double s = (t - k0.t) / h;
  const double s2 = s * s, s3 = s2 * s;
  const JointVector m0 = k0.qd * h, m1 = k1.qd * h;
  TrajectorySample out;
  out.q = (2 * s3 - 3 * s2 + 1) * k0.q + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * k1.q + (s3 - s2) * m1;
  out.qd = ((6 * s2 - 6 * s) * k0.q + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * k1.q + (3 * s2 - 2 * s) * m1) / h;
  out.qdd = ((12 * s - 6) * k0.q + (6 * s - 4) * m0 + (-12 * s + 6) * k1.q + (6 * s - 2) * m1) / (h * h);
  return out;
}

}  // namespace

Trajectory::Trajectory(std::vector<TrajectoryKnot> knots) : knots_(std::move(knots)) {
  for (size_t i = 1; i < knots_.size(); ++i)
    if (!(knots_[i].t > knots_[i - 1].t)) throw std::invalid_argument("trajectory knots must increase in time");
}

TrajectorySample Trajectory::sample(double t) const {
  TrajectorySample out;
  if (knots_.empty()) return out;
  if (!(t > 0.0)) {
    out.q = knots_.front().q;
    out.qd = knots_.front().qd;
    if (knots_.size() > 1) out.qdd = hermite(knots_[0], knots_[1], knots_[0].t).qdd;
    return out;
  }
  if (t >= knots_.back().t) {
    out.q = knots_.back().q;
    out.qd = knots_.back().qd;
    if (knots_.size() > 1) out.qdd = hermite(knots_[knots_.size() - 2], knots_.back(), knots_.back().t).qdd;
    return out;
  }
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t,
                                   [](double x, const TrajectoryKnot& k) { return x < k.t; });
  const size_t i = static_cast<size_t>(it - knots_.begin());
  return hermite(knots_[i - 1], knots_[i], t);
}

double Trajectory::limit_ratio(const ArmModel& model) const {
  double ratio = 0.0;
  for (size_t k = 1; k < knots_.size(); ++k) {
    const TrajectoryKnot& a = knots_[k - 1];
    const TrajectoryKnot& b = knots_[k];
    const TrajectorySample s0 = hermite(a, b, a.t), s1 = hermite(a, b, b.t);
    for (int i = 0; i < kNumJoints; ++i) {
      const double v = model.limits[i].velocity, acc = model.limits[i].acceleration;
      ratio = std::max({ratio, std::abs(s0.qd[i]) / v, std::abs(s1.qd[i]) / v, std::abs(s0.qdd[i]) / acc,
                        std::abs(s1.qdd[i]) / acc});
      // velocity is quadratic in time: its vertex where the (linear) acceleration is zero
      if ((s0.qdd[i] < 0) != (s1.qdd[i] < 0)) {
        const double f = s0.qdd[i] / (s0.qdd[i] - s1.qdd[i]);
        const double tv = a.t + f * (b.t - a.t);
        ratio = std::max(ratio, std::abs(hermite(a, b, tv).qd[i]) / v);
      }
    }
  }
  return ratio;
}

JointVector Trajectory::max_speeds() const {
  JointVector v = JointVector::Zero();
  for (const TrajectoryKnot& k : knots_) v = v.cwiseMax(k.qd.cwiseAbs());
  for (size_t k = 1; k < knots_.size(); ++k) {
    const TrajectoryKnot& a = knots_[k - 1];
    const TrajectoryKnot& b = knots_[k];
    const TrajectorySample s0 = hermite(a, b, a.t), s1 = hermite(a, b, b.t);
    for (int i = 0; i < kNumJoints; ++i) {
      if ((s0.qdd[i] < 0) != (s1.qdd[i] < 0)) {
        const double f = s0.qdd[i] / (s0.qdd[i] - s1.qdd[i]);
        v[i] = std::max(v[i], std::abs(hermite(a, b, a.t + f * (b.t - a.t)).qd[i]));
      }
    }
  }
  return v;
}

Trajectory Trajectory::stretched(double factor) const {
  std::vector<TrajectoryKnot> k = knots_;
  for (TrajectoryKnot& x : k) {
    x.t *= factor;
    x.qd /= factor;
  }
  return Trajectory(std::move(k));
}

Trajectory time_parameterize(const std::vector<JointVector>& path, const ArmModel& model,
                             const TimingOptions& options) {
  std::vector<TrajectoryKnot> knots;
  if (path.empty()) return Trajectory();
  knots.push_back({0.0, path.front(), JointVector::Zero()});
  double t = 0.0;
  for (size_t k = 1; k < path.size(); ++k) {
    const JointVector d = path[k] - path[k - 1];
    // the segment's speed and acceleration in s per second: the tightest joint decides
    double v = 1e300, a = 1e300;
    bool moves = false;
    for (int i = 0; i < kNumJoints; ++i) {
      const double di = std::abs(d[i]);
      if (di < kTinyDelta) continue;
      moves = true;
      v = std::min(v, options.velocity_scale * model.limits[i].velocity / di);
      a = std::min(a, options.acceleration_scale * model.limits[i].acceleration / di);
    }
    if (!moves) continue;
    const Profile p = trapezoid(1.0, v, a);
    for (size_t j = 1; j < p.knots.size(); ++j) {
      const auto& [tj, s, sd] = p.knots[j];
      const bool last = j + 1 == p.knots.size();
      // the segment's end is the waypoint itself, bit for bit
      knots.push_back({t + tj, last ? path[k] : JointVector(path[k - 1] + s * d), sd * d});
    }
    t += p.knots.back()[0];
  }
  if (knots.size() == 1) return Trajectory(std::move(knots));
  return Trajectory(std::move(knots));
}

Trajectory time_parameterize_dense(const std::vector<JointVector>& path, const std::vector<double>& u,
                                   double speed, double accel, const ArmModel& model,
                                   const TimingOptions& options) {
  if (path.size() < 2 || u.size() != path.size()) return time_parameterize(path, model, options);
  const double length = u.back() - u.front();
  const Profile p = trapezoid(length, speed, accel);
  // u(t) and udot(t) of the profile, inverted at each knot's u
  auto time_at = [&](double x) {
    const double s = x - u.front();
    for (size_t j = 1; j < p.knots.size(); ++j) {
      const auto& [t0, s0, v0] = p.knots[j - 1];
      const auto& [t1, s1, v1] = p.knots[j];
      if (s > s1 && j + 1 < p.knots.size()) continue;
      const double acc = (v1 - v0) / (t1 - t0);
      double dt;
      if (std::abs(acc) < 1e-15) {
        dt = (s - s0) / v0;
      } else {
        // s - s0 = v0 dt + acc dt^2 / 2
        const double disc = std::max(0.0, v0 * v0 + 2.0 * acc * (s - s0));
        dt = (-v0 + std::sqrt(disc)) / acc;
      }
      dt = std::clamp(dt, 0.0, t1 - t0);
      return std::array<double, 2>{t0 + dt, v0 + acc * dt};
    }
    return std::array<double, 2>{p.knots.back()[0], 0.0};
  };
  std::vector<TrajectoryKnot> knots;
  for (size_t k = 0; k < path.size(); ++k) {
    const auto [t, ud] = time_at(u[k]);
    // dq/du by central differences (one-sided at the ends)
    const size_t lo = k == 0 ? 0 : k - 1, hi = k + 1 == path.size() ? k : k + 1;
    const JointVector dqdu = (path[hi] - path[lo]) / (u[hi] - u[lo]);
    const bool end = k == 0 || k + 1 == path.size();
    if (!knots.empty() && !(t > knots.back().t)) continue;  // coincident samples
    knots.push_back({t, path[k], end ? JointVector::Zero() : JointVector(dqdu * ud)});
  }
  if (knots.back().q != path.back()) knots.back().q = path.back();
  Trajectory traj(std::move(knots));
  // the speed profile is in metres; the joints must stay within their limits
  const double scale_v = options.velocity_scale, scale_a = options.acceleration_scale;
  const double r = traj.limit_ratio(model);
  const double need = std::max(r / std::min(scale_v, 1.0), std::sqrt(r / std::min(scale_a, 1.0)));
  return need > 1.0 ? traj.stretched(need) : traj;
}

}  // namespace jenga::planners
