// Path shortcutting (Geraerts and Overmars 2007, "Creating high-quality paths
// for motion planning"): first drop every waypoint the straight segment can
// skip (greedy, from each waypoint to the farthest one it sees), then try
// random shortcuts between two points on the path; each accepted shortcut
// passed the motion validator, so the path stays valid. Seeded (STYLE.md).
//
// The arm stops at every waypoint (trajectory.h: rest-to-rest segments), so
// the shortest path is not the quickest: each corner costs a stop and a
// start. Given the joint speed and acceleration limits, a shortcut is kept
// when it makes the path quicker to run (sum of the time-optimal
// rest-to-rest segment times), not merely shorter, and a last greedy pass
// drops every waypoint the random shortcuts made skippable.
#pragma once

#include <random>
#include <vector>

#include "planners/validity.h"

namespace jenga::planners {

struct ShortcutOptions {
  int iterations = 60;  // random shortcut attempts after the greedy pass
  // the limits the path will be timed with (rad/s, rad/s^2, both positive):
  // the objective is then the time to run the path; zero: its length
  JointVector max_velocity = JointVector::Zero();
  JointVector max_acceleration = JointVector::Zero();
};

// the time-optimal rest-to-rest time of the straight segment a-b under
// per-joint box limits (the profile time_parameterize() gives it), s
double segment_time(const JointVector& a, const JointVector& b, const JointVector& max_velocity,
                    const JointVector& max_acceleration);

std::vector<JointVector> shortcut_path(std::vector<JointVector> path, const MotionValidator& motion,
                                       const ShortcutOptions& options, std::mt19937_64& rng);

// sum of the Euclidean joint-space lengths of the segments (rad)
double path_length(const std::vector<JointVector>& path);

}  // namespace jenga::planners
