#include "planners/collision_world.h"

#include <algorithm>

namespace jenga::planners {

namespace {

// a leaf holds this many boxes at most: at 2 the tower's 54 blocks give a
// tree of depth 5, and a leaf costs two exact tests
constexpr int kLeafSize = 2;
// a box whose largest half extent exceeds this many times the median one is
// "big" and kept out of the tree (the table is 16x a block's)
constexpr double kBigFactor = 4.0;
// a rotation within this of a signed permutation (e.g. a block turned by
// M_PI / 2, whose cosine is 6e-17) is treated as axis-aligned: the bounds then
// differ from the box by under 1e-13 m for boxes under 10 m
constexpr double kAlignedTol = 1e-14;

// squared distance from c to the axis-aligned box [lo, hi]
double aabb_distance2(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = (lo - c).cwiseMax(c - hi).cwiseMax(0.0);
  return d.squaredNorm();
}

}  // namespace

CollisionWorld::CollisionWorld(std::vector<ObstacleBox> boxes, const std::vector<ObstacleArm>& arms)
    : boxes_(std::move(boxes)), arms_(arms) {
  flat_.reserve(boxes_.size());
  for (const ObstacleBox& b : boxes_) {
    FlatBox f{b.X_WO.linear().transpose(), b.X_WO.translation(), b.half_extents, false, {}, {}};
    const Eigen::Matrix3d A = f.R_OW.cwiseAbs();
    f.aligned = ((A.array() < kAlignedTol) || (A.array() > 1.0 - kAlignedTol)).all();
    const Eigen::Vector3d e = A.transpose() * f.h;
    f.lo = f.c - e;
    f.hi = f.c + e;
    flat_.push_back(f);
  }
  std::vector<double> sizes;
  for (const ObstacleBox& b : boxes_) sizes.push_back(b.half_extents.maxCoeff());
  if (!sizes.empty()) {
    std::vector<double> sorted = sizes;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median = sorted[sorted.size() / 2];
    for (size_t i = 0; i < boxes_.size(); ++i) {
      if (sizes[i] > kBigFactor * median) {
        big_.push_back(static_cast<int>(i));
      } else {
        order_.push_back(static_cast<int>(i));
      }
    }
  }
  if (!order_.empty()) build(0, static_cast<int>(order_.size()));

  // other arms: their world spheres grouped by body, each group with a bound
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (size_t a = 0; a < arms_.size(); ++a) {
    const ArmSpheres& s = *arms_[a].spheres;
    const std::vector<Ball> balls = world_balls(s, arms_[a].X_WB, arms_[a].q);
    const BodyFrames f = body_frames(*s.model, arms_[a].X_WB, arms_[a].q);
    for (int b = 0; b < kNumBodies; ++b) {
      const Body& body = s.bodies[b];
      ArmGroup g;
      g.arm = static_cast<int>(a);
      g.body = b;
      g.first = static_cast<int>(arm_balls_.size());
      g.count = body.count;
      g.bound = {f.apply(body.joints, body.bound.c), body.bound.r};
      for (int i = 0; i < body.count; ++i) arm_balls_.push_back(balls[body.first + i]);
      groups_.push_back(g);
      lo = lo.cwiseMin(g.bound.c - Eigen::Vector3d::Constant(g.bound.r));
      hi = hi.cwiseMax(g.bound.c + Eigen::Vector3d::Constant(g.bound.r));
    }
  }
  if (!groups_.empty()) arms_bound_ = {0.5 * (lo + hi), 0.5 * (hi - lo).norm()};
}

int CollisionWorld::build(int first, int count) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (int i = first; i < first + count; ++i) {
    const FlatBox& b = flat_[order_[i]];
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  nodes_[index].lo = lo;
  nodes_[index].hi = hi;
  if (count <= kLeafSize) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  // median split of the box centres along the longest extent
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count,
                   [&](int a, int b) { return flat_[a].c[axis] < flat_[b].c[axis]; });
  const int left = build(first, half);
  const int right = build(first + half, count - half);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

bool CollisionWorld::sphere_box(const FlatBox& b, const Eigen::Vector3d& c, double r2) const {
  if (b.aligned) return aabb_distance2(b.lo, b.hi, c) < r2;
  // distance from the centre to the box, in the box frame (Ericson, RTCD 5.1.4)
  const Eigen::Vector3d p = b.R_OW * (c - b.c);
  const Eigen::Vector3d d = (p.cwiseAbs() - b.h).cwiseMax(0.0);
  return d.squaredNorm() < r2;
}

bool CollisionWorld::may_touch_box(const Eigen::Vector3d& c, double r) const {
  if (!big_.empty()) return true;
  return !nodes_.empty() && aabb_distance2(nodes_[0].lo, nodes_[0].hi, c) < r * r;
}

bool CollisionWorld::may_touch_arm(const Eigen::Vector3d& c, double r) const {
  if (groups_.empty()) return false;
  const double s = r + arms_bound_.r;
  return (c - arms_bound_.c).squaredNorm() < s * s;
}

int CollisionWorld::first_box_hit(const Eigen::Vector3d& c, double r) const { return first_box_hit(c, r, ~0u); }

uint32_t CollisionWorld::box_parts(const Eigen::Vector3d& c, double r) const {
  if (big_.size() >= 31) return ~0u;
  const double r2 = r * r;
  uint32_t parts = 0;
  for (size_t i = 0; i < big_.size(); ++i)
    if (sphere_box(flat_[big_[i]], c, r2)) parts |= 1u << i;
  if (!nodes_.empty() && aabb_distance2(nodes_[0].lo, nodes_[0].hi, c) < r2) parts |= kTreePart;
  return parts;
}

int CollisionWorld::first_box_hit(const Eigen::Vector3d& c, double r, uint32_t parts) const {
  const double r2 = r * r;
  for (size_t i = 0; i < big_.size(); ++i)
    if ((i >= 31 || (parts >> i & 1)) && sphere_box(flat_[big_[i]], c, r2)) return big_[i];
  if (nodes_.empty() || !(parts & kTreePart)) return -1;
  // iterative descent with a small fixed stack; depth is log2(boxes / leaf)
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (aabb_distance2(n.lo, n.hi, c) >= r2) continue;
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i)
        if (sphere_box(flat_[order_[i]], c, r2)) return order_[i];
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return -1;
}

uint64_t CollisionWorld::arm_groups(const Eigen::Vector3d& c, double r) const {
  if (groups_.size() > 64) return ~0ull;
  uint64_t mask = 0;
  for (size_t g = 0; g < groups_.size(); ++g) {
    const double s = r + groups_[g].bound.r;
    if ((c - groups_[g].bound.c).squaredNorm() < s * s) mask |= 1ull << g;
  }
  return mask;
}

std::array<int, 2> CollisionWorld::first_arm_hit(const Eigen::Vector3d& c, double r, uint64_t groups) const {
  for (size_t gi = 0; gi < groups_.size(); ++gi) {
    if (gi < 64 && !(groups >> gi & 1)) continue;
    const ArmGroup& g = groups_[gi];
    const double s = r + g.bound.r;
    if ((c - g.bound.c).squaredNorm() >= s * s) continue;
    for (int i = g.first; i < g.first + g.count; ++i) {
      const Ball& b = arm_balls_[i];
      const double t = r + b.r;
      if ((c - b.c).squaredNorm() < t * t) return {g.arm, g.body};
    }
  }
  return {-1, -1};
}

}  // namespace jenga::planners
