// Two arms moving at once: a plan is checked against the other arm's timed
// trajectory. Both trajectories are sampled at a common time step chosen so
// that between samples no sphere of either arm moves more than margin / 2
// (each arm's sphere speed is at most sum_i max|qd_i| lever_i, with max|qd_i|
// exact over the trajectory's cubic pieces), so the distance of any pair changes by at most
// `margin`; every sphere is inflated by margin / 2 at the samples, hence a
// clean sampled check means the continuous motions never meet.
#pragma once

#include <optional>

#include "planners/arm_spheres.h"
#include "planners/trajectory.h"

namespace jenga::planners {

struct TimedArm {
  const ArmSpheres* spheres = nullptr;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  const Trajectory* trajectory = nullptr;  // before its start and after its end the arm rests
  double start_time = 0.0;                  // s, when the trajectory starts
};

struct ArmConflict {
  double t = 0.0;   // s, the first sampled time the arms' spheres overlap
  int body_a = -1;  // body of arm a
  int body_b = -1;  // body of arm b
};

// the first conflict between the two timed arms, or nullopt if they never meet
std::optional<ArmConflict> first_conflict(const TimedArm& a, const TimedArm& b,
                                          double margin = 0.002);

// the smallest delay (a multiple of `step`, up to `max_delay`) by which arm a
// can start after its nominal start time without meeting arm b; nullopt if none
std::optional<double> earliest_safe_delay(TimedArm a, const TimedArm& b, double step = 0.1,
                                          double max_delay = 30.0, double margin = 0.002);

}  // namespace jenga::planners
