// RRT-Connect (Kuffner and LaValle, ICRA 2000), the seed's bidirectional tree
// (IV.B) made complete: a forward tree from the start and a backward tree from
// the goal; each iteration EXTENDs one tree toward a random sample, then
// CONNECTs the other tree toward the new node with repeated steps until it
// reaches it or is trapped; the trees swap roles every iteration. The budget
// is counted in iterations, never wall time, so a seed fixes the plan
// (DESIGN.md "Determinism"), and an exhausted budget is an explicit answer
// (IV.C.2), not an error message.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "planners/validity.h"

namespace jenga::planners {

struct RrtOptions {
  int max_iterations = 20000;
  // largest joint-space step of EXTEND (rad, Euclidean): chosen by the bench
  // over all its problems (bench/planning_bench), not for one case
  double range = 1.5;
  // probability of steering toward the other tree's root instead of a sample
  double goal_bias = 0.05;
  // samples are drawn uniformly in [lower, upper]
  JointVector lower = JointVector::Constant(-3.141592653589793);
  JointVector upper = JointVector::Constant(3.141592653589793);
  // try the straight segment start -> goal before growing trees
  bool try_direct = true;
};

struct RrtStats {
  int iterations = 0;
  int start_tree_nodes = 0;
  int goal_tree_nodes = 0;
  uint64_t checks = 0;   // configuration checks (of the validity checker)
  uint64_t motions = 0;  // segment checks (of the motion validator)
  double seconds = 0.0;  // wall time, a statistic only, never a budget
};

enum class RrtStatus { kSolved, kNoPath, kStartInvalid, kGoalInvalid };
const char* to_string(RrtStatus s);

struct RrtResult {
  RrtStatus status = RrtStatus::kNoPath;
  std::vector<JointVector> path;  // start ... goal, each segment valid for the motion validator
  int goal_index = -1;            // which of the goals the path reaches
  RrtStats stats;
};

RrtResult rrt_connect(const JointVector& start, const JointVector& goal, const ValidityChecker& checker,
                      const MotionValidator& motion, const RrtOptions& options, std::mt19937_64& rng);

// a goal set (e.g. every collision-free IK solution of a tool pose): the
// backward tree starts with one root per goal, so the plan reaches whichever
// solution is connected, not merely the nearest. The direct segments are
// tried in the given order. Goals must be valid (checked: kGoalInvalid if none is).
RrtResult rrt_connect(const JointVector& start, const std::vector<JointVector>& goals, const ValidityChecker& checker,
                      const MotionValidator& motion, const RrtOptions& options, std::mt19937_64& rng);

}  // namespace jenga::planners
