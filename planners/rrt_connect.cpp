#include "planners/rrt_connect.h"

#include <algorithm>
#include <chrono>

#include "planners/nearest_neighbors.h"

namespace jenga::planners {

namespace {

struct Tree {
  NearestNeighbors nn;
  std::vector<int> parent;
  int add(const JointVector& q, int from) {
    nn.add(q);
    parent.push_back(from);
    return static_cast<int>(parent.size()) - 1;
  }
  // the root of a node
  int root(int node) const {
    while (parent[node] >= 0) node = parent[node];
    return node;
  }
  // root ... node
  std::vector<JointVector> branch(int node) const {
    std::vector<JointVector> out;
    for (int n = node; n >= 0; n = parent[n]) out.push_back(nn.point(n));
    std::reverse(out.begin(), out.end());
    return out;
  }
};

enum class Step { kTrapped, kAdvanced, kReached };

// one EXTEND step from node `from` toward q: at most `range` away
Step extend_from(Tree& t, int from, const JointVector& q, double range, const MotionValidator& motion,
                 int& added) {
  const JointVector& near = t.nn.point(from);
  const JointVector d = q - near;
  const double dist = d.norm();
  const bool reach = dist <= range;
  const JointVector target = reach ? q : JointVector(near + d * (range / dist));
  if (!motion.check_motion(near, target)) return Step::kTrapped;
  added = t.add(target, from);
  return reach ? Step::kReached : Step::kAdvanced;
}

}  // namespace

const char* to_string(RrtStatus s) {
  switch (s) {
    case RrtStatus::kSolved: return "solved";
    case RrtStatus::kNoPath: return "no path within the iteration budget";
    case RrtStatus::kStartInvalid: return "start invalid";
    case RrtStatus::kGoalInvalid: return "goal invalid";
  }
  return "unknown";
}

RrtResult rrt_connect(const JointVector& start, const JointVector& goal, const ValidityChecker& checker,
                      const MotionValidator& motion, const RrtOptions& options, std::mt19937_64& rng) {
  return rrt_connect(start, std::vector<JointVector>{goal}, checker, motion, options, rng);
}

RrtResult rrt_connect(const JointVector& start, const std::vector<JointVector>& goals, const ValidityChecker& checker,
                      const MotionValidator& motion, const RrtOptions& options, std::mt19937_64& rng) {
  const auto t0 = std::chrono::steady_clock::now();
  const uint64_t checks0 = checker.checks();
  const uint64_t motions0 = motion.motions();
  RrtResult result;
  Tree trees[2];
  auto finish = [&](RrtStatus status) {
    result.status = status;
    result.stats.start_tree_nodes = static_cast<int>(trees[0].parent.size());
    result.stats.goal_tree_nodes = static_cast<int>(trees[1].parent.size());
    result.stats.checks = checker.checks() - checks0;
    result.stats.motions = motion.motions() - motions0;
    result.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  };
  if (!checker.is_valid(start)) return finish(RrtStatus::kStartInvalid);
  std::vector<int> goal_of_node;  // goal tree node -> index into goals, for roots
  for (size_t g = 0; g < goals.size(); ++g) {
    if (!checker.is_valid(goals[g])) continue;
    trees[1].add(goals[g], -1);
    goal_of_node.push_back(static_cast<int>(g));
  }
  if (goal_of_node.empty()) return finish(RrtStatus::kGoalInvalid);
  const int goal_roots = static_cast<int>(goal_of_node.size());
  trees[0].add(start, -1);
  if (options.try_direct) {
    for (int r = 0; r < goal_roots; ++r) {
      if (motion.check_motion(start, trees[1].nn.point(r))) {
        result.path = {start, trees[1].nn.point(r)};
        result.goal_index = goal_of_node[r];
        return finish(RrtStatus::kSolved);
      }
    }
  }
  std::uniform_int_distribution<int> pick_root(0, goal_roots - 1);

  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const JointVector span = options.upper - options.lower;
  int a = 0;  // the tree extended this iteration; the other connects
  for (int it = 0; it < options.max_iterations; ++it) {
    result.stats.iterations = it + 1;
    Tree& ta = trees[a];
    Tree& tb = trees[1 - a];
    JointVector q;
    if (unit(rng) < options.goal_bias) {
      // the other tree's root (one of the goals when that is the goal tree)
      q = tb.nn.point(a == 0 ? pick_root(rng) : 0);
    } else {
      for (int i = 0; i < kNumJoints; ++i) q[i] = options.lower[i] + span[i] * unit(rng);
    }
    int added = -1;
    if (extend_from(ta, ta.nn.nearest(q), q, options.range, motion, added) != Step::kTrapped) {
      // CONNECT: step the other tree toward the new node until reached or trapped
      const JointVector target = ta.nn.point(added);
      int from = tb.nn.nearest(target);
      Step s = Step::kAdvanced;
      int b_added = from;
      while (s == Step::kAdvanced) {
        s = extend_from(tb, from, target, options.range, motion, b_added);
        from = b_added;
      }
      if (s == Step::kReached) {
        // the two branches meet at `target` (present in both trees once)
        std::vector<JointVector> pa = ta.branch(added);
        std::vector<JointVector> pb = tb.branch(b_added);
        if (a == 1) std::swap(pa, pb);  // pa from the start tree, pb from the goal tree
        result.goal_index = goal_of_node[(a == 0 ? tb : ta).root(a == 0 ? b_added : added)];
        result.path = pa;
        for (auto it2 = pb.rbegin() + 1; it2 != pb.rend(); ++it2) result.path.push_back(*it2);
        return finish(RrtStatus::kSolved);
      }
    }
    a = 1 - a;
  }
  return finish(RrtStatus::kNoPath);
}

}  // namespace jenga::planners
