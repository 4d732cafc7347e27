// Path shortcutting (Geraerts and Overmars 2007, "Creating high-quality paths
// for motion planning"): first drop every waypoint the straight segment can
// skip (greedy, from each waypoint to the farthest one it sees), then try
// random shortcuts between two points on the path; each accepted shortcut
// passed the motion validator, so the path stays valid. Seeded (STYLE.md).
#pragma once

#include <random>
#include <vector>

#include "planners/validity.h"

namespace jenga::planners {

struct ShortcutOptions {
  int iterations = 60;  // random shortcut attempts after the greedy pass
};

std::vector<JointVector> shortcut_path(std::vector<JointVector> path, const MotionValidator& motion,
                                       const ShortcutOptions& options, std::mt19937_64& rng);

// sum of the Euclidean joint-space lengths of the segments (rad)
double path_length(const std::vector<JointVector>& path);

}  // namespace jenga::planners
