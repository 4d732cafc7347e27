#include "planners/nearest_neighbors.h"

#include <limits>

namespace jenga::planners {

void NearestNeighbors::clear() {
  points_.clear();
  nodes_.clear();
}

void NearestNeighbors::reserve(size_t n) {
  points_.reserve(n);
  nodes_.reserve(n);
}

void NearestNeighbors::add(const JointVector& q) {
  const int id = static_cast<int>(points_.size());
  points_.push_back(q);
  nodes_.emplace_back();
  if (id == 0) return;
  // descend from the root to a free child slot; the new node splits on the next axis
  int n = 0;
  while (true) {
    Node& node = nodes_[n];
    int& child = q[node.axis] < points_[n][node.axis] ? node.left : node.right;
    if (child < 0) {
      child = id;
      nodes_[id].axis = (node.axis + 1) % kNumJoints;
      return;
    }
    n = child;
  }
}

int NearestNeighbors::nearest_linear(const JointVector& q) const {
  int best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < points_.size(); ++i) {
    const double d2 = (points_[i] - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(i);
    }
  }
  return best;
}

int NearestNeighbors::nearest(const JointVector& q) const {
  if (points_.size() < kLinearBelow) return nearest_linear(q);
  int best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  search(0, q, best, best_d2);
  return best;
}

void NearestNeighbors::search(int n, const JointVector& q, int& best, double& best_d2) const {
  // depth is the tree depth: O(log n) for random insertions
  if (n < 0) return;
  const double d2 = (points_[n] - q).squaredNorm();
  if (d2 < best_d2) {
    best_d2 = d2;
    best = n;
  }
  const Node& node = nodes_[n];
  const double diff = q[node.axis] - points_[n][node.axis];
  search(diff < 0 ? node.left : node.right, q, best, best_d2);
  // the far side can hold a nearer point only if the splitting plane is nearer than the best
  if (diff * diff < best_d2) search(diff < 0 ? node.right : node.left, q, best, best_d2);
}

}  // namespace jenga::planners
