// Nearest-neighbour search over a growing tree of configurations (RRT's
// NEAREST). Below `kLinearBelow` points a flat linear scan wins (no pointer
// chasing); above, an insert-only k-d tree (Bentley 1975) splitting on the
// axes in turn keeps queries logarithmic as the tree grows. Euclidean metric
// in joint space, as OMPL's RealVectorStateSpace.
#pragma once

#include <vector>

#include "robots/types.h"

namespace jenga::planners {

class NearestNeighbors {
 public:
  // measured with planners tests (NearestNeighbors.KdTreeMatchesLinear): the
  // scan of 64 points costs about as much as a k-d descent
  static constexpr int kLinearBelow = 64;

  void clear();
  void reserve(size_t n);
  // adds point `q` with the caller's index `id` (ids are 0, 1, 2, ... in order)
  void add(const JointVector& q);
  // the id of the nearest point; the structure must not be empty
  int nearest(const JointVector& q) const;
  // the nearest by a plain scan (tests, and small sizes)
  int nearest_linear(const JointVector& q) const;
  size_t size() const { return points_.size(); }
  const JointVector& point(int id) const { return points_[id]; }

 private:
  struct Node {
    int left = -1, right = -1;  // child node ids (same as point ids)
    int axis = 0;
  };
  void search(int node, const JointVector& q, int& best, double& best_d2) const;

  std::vector<JointVector> points_;
  std::vector<Node> nodes_;  // node i holds point i
};

}  // namespace jenga::planners
