// Timed joint trajectories the physics servos follow. The seed's V-REP arm
// moved each joint at its own pace, so the executed path left the checked one
// (IV.C.1, second point). Here every joint follows one path parameter s(t):
// all joints start and stop together and the arm stays on the checked
// segment. A trajectory is a chain of cubic Hermite pieces between knots
// (t, q, qd): continuous in position and velocity, exact at the knots.
#pragma once

#include <array>
#include <vector>

#include "robots/arm_model.h"

namespace jenga::planners {

struct TrajectoryKnot {
  double t = 0.0;
  JointVector q = JointVector::Zero();
  JointVector qd = JointVector::Zero();
};

struct TrajectorySample {
  JointVector q = JointVector::Zero();
  JointVector qd = JointVector::Zero();
  JointVector qdd = JointVector::Zero();
};

class Trajectory {
 public:
  Trajectory() = default;
  // knots with strictly increasing t, starting at t = 0
  explicit Trajectory(std::vector<TrajectoryKnot> knots);

  bool empty() const { return knots_.empty(); }
  double duration() const { return knots_.empty() ? 0.0 : knots_.back().t; }
  // position, velocity and acceleration at t, clamped to [0, duration]; at the
  // ends the knots are returned exactly (endpoints exact)
  TrajectorySample sample(double t) const;
  const std::vector<TrajectoryKnot>& knots() const { return knots_; }

  // the largest of |qd_i| / v_i and |qdd_i| / a_i over the whole trajectory,
  // exact for cubic pieces (velocity extremes at the ends or the vertex,
  // acceleration is linear within a piece)
  double limit_ratio(const ArmModel& model) const;
  // the largest |qd_i| of each joint over the whole trajectory (exact, as above)
  JointVector max_speeds() const;
  // the same trajectory run `factor` times slower
  Trajectory stretched(double factor) const;

 private:
  std::vector<TrajectoryKnot> knots_;
};

struct TimingOptions {
  double velocity_scale = 1.0;      // fraction of the UR3 joint speed limits
  double acceleration_scale = 1.0;  // fraction of the acceleration limits
};

// rest-to-rest along each straight segment of `path`: a trapezoidal (or
// triangular) profile of s in [0, 1] that is time-optimal for the segment
// under the box limits |d_i sdot| <= v_i and |d_i sddot| <= a_i. The arm stops
// at each waypoint; after shortcutting a path has few. Zero-length segments
// are skipped.
Trajectory time_parameterize(const std::vector<JointVector>& path, const ArmModel& model,
                             const TimingOptions& options = {});

// a dense path (e.g. IK samples of a Cartesian line, u_k its arc parameter in
// metres) run at a trapezoidal speed profile of u with peak `speed` (m/s) and
// `accel` (m/s^2); velocities at the knots by central differences of q(u).
// Slowed down uniformly if a joint limit would be exceeded.
Trajectory time_parameterize_dense(const std::vector<JointVector>& path, const std::vector<double>& u,
                                   double speed, double accel, const ArmModel& model,
                                   const TimingOptions& options = {});

}  // namespace jenga::planners
