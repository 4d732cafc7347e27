// An independent brute-force collision check for tests: every sphere against
// every box (no tree, no broadphase), every self pair from the arm's list,
// sampled ten times denser than the motion validator's guarantee needs.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "planners/arm_spheres.h"
#include "planners/collision_world.h"
#include "planners/trajectory.h"
#include "robots/kinematics.h"

namespace jenga::planners::testing {

// brute-force distance test of a sphere against a box, by projection
inline bool ball_in_box(const Ball& b, const ObstacleBox& box) {
  const Eigen::Vector3d p = box.X_WO.linear().transpose() * (b.c - box.X_WO.translation());
  Eigen::Vector3d q;
  for (int i = 0; i < 3; ++i) q[i] = std::max(-box.half_extents[i], std::min(box.half_extents[i], p[i]));
  return (p - q).norm() < b.r;
}

// distance from point p to segment a-b, by projection
inline double point_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::max(0.0, std::min(1.0, (p - a).dot(d) / l2)) : 0.0;
  return (a + t * d - p).norm();
}

// distance between two segments by golden-section search on the convex
// function s -> distance(a(s), segment c-d); 40 steps shrink the interval
// to 1e-8 of the segment (under 1e-8 m of distance error here)
inline double segment_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                              const Eigen::Vector3d& d) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = 0.0, hi = 1.0;
  auto f = [&](double s) { return point_segment(a + s * (b - a), c, d); };
  for (int k = 0; k < 40; ++k) {
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (f(m1) < f(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  return std::min({f(0.5 * (lo + hi)), f(0.0), f(1.0)});
}

// "" if free, else a description of the first contact
inline std::string brute_force_check(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB,
                                     const std::vector<ObstacleBox>& boxes, const JointVector& q,
                                     const std::vector<Ball>& others = {}) {
  const std::vector<Ball> w = world_balls(arm, X_WB, q);
  // a plain cull: the world bounds of every box but the largest (the table)
  // are computed here, independently of the planner's tree
  size_t largest = 0;
  for (size_t i = 0; i < boxes.size(); ++i)
    if (boxes[i].half_extents.prod() > boxes[largest].half_extents.prod()) largest = i;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (size_t i = 0; i < boxes.size(); ++i) {
    if (i == largest) continue;
    const Eigen::Vector3d e = boxes[i].X_WO.linear().cwiseAbs() * boxes[i].half_extents;
    lo = lo.cwiseMin(boxes[i].X_WO.translation() - e);
    hi = hi.cwiseMax(boxes[i].X_WO.translation() + e);
  }
  auto near_cluster = [&](const Ball& b) {
    return ((lo - b.c).cwiseMax(b.c - hi).cwiseMax(0.0)).norm() < b.r;
  };
  for (const Ball& a : w)
    for (const Ball& o : others)
      if ((a.c - o.c).norm() < a.r + o.r) return "against the other arm";
  for (int b = 1; b < kNumBodies; ++b) {
    const Body& body = arm.bodies[b];
    for (int s = body.first; s < body.first + body.count; ++s) {
      if (!boxes.empty() && ball_in_box(w[s], boxes[largest])) return "body " + std::to_string(b) + " in " + boxes[largest].name;
      if (!near_cluster(w[s])) continue;
      for (const ObstacleBox& box : boxes)
        if (ball_in_box(w[s], box)) return "body " + std::to_string(b) + " in " + box.name;
    }
  }
  // self: the capsules of the checked pairs, posed by fk_links (not the planner's frames)
  const LinkPoses L = fk_links(*arm.model, q);
  std::array<Eigen::Isometry3d, kNumBodies> X;
  for (int b = 0; b < kNumBodies; ++b)
    X[b] = X_WB * (b < kToolBody ? L.X_BL[b] * arm.model->M_link[b].inverse() : L.X_BF * arm.model->M_flange.inverse());
  auto posed = [&](int b, const Capsule& c) { return std::array<Eigen::Vector3d, 2>{X[b] * c.a, X[b] * c.b}; };
  for (const auto& [a, b] : arm.self_pairs) {
    const Body& A = arm.bodies[a];
    const Body& B = arm.bodies[b];
    for (int i = A.cap_first; i < A.cap_first + A.cap_count; ++i)
      for (int j = B.cap_first; j < B.cap_first + B.cap_count; ++j) {
        const auto x = posed(a, arm.capsules[i]);
        const auto y = posed(b, arm.capsules[j]);
        // cull by each capsule's enclosing sphere (about its midpoint)
        const double rx = 0.5 * (x[1] - x[0]).norm() + arm.capsules[i].radius;
        const double ry = 0.5 * (y[1] - y[0]).norm() + arm.capsules[j].radius;
        if ((0.5 * (x[0] + x[1]) - 0.5 * (y[0] + y[1])).norm() >= rx + ry) continue;
        if (segment_segment(x[0], x[1], y[0], y[1]) < arm.capsules[i].radius + arm.capsules[j].radius)
          return "self " + std::to_string(a) + "-" + std::to_string(b);
      }
  }
  return "";
}

// samples the trajectory at least ten times denser than the motion validator:
// within each knot interval the arm moves monotonically along a straight
// joint segment dq (rest-to-rest profiles), so its spheres travel at most
// travel_bound(dq); uniform time samples in a ramp are at most twice as far
// apart in travel as on average, so 20 x travel / margin samples per interval
// leave under margin / 10 of travel between samples
inline std::string fine_check_trajectory(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB,
                                         const std::vector<ObstacleBox>& boxes, const Trajectory& traj,
                                         double margin, const std::vector<Ball>& others = {}) {
  const auto& knots = traj.knots();
  for (size_t k = 1; k < knots.size(); ++k) {
    const double travel = travel_bound(arm, knots[k].q - knots[k - 1].q);
    const int n = std::max(1, static_cast<int>(std::ceil(20.0 * travel / margin)));
    for (int j = 0; j <= n; ++j) {
      const double t = knots[k - 1].t + (knots[k].t - knots[k - 1].t) * j / n;
      const std::string hit = brute_force_check(arm, X_WB, boxes, traj.sample(t).q, others);
      if (!hit.empty()) return "t=" + std::to_string(t) + ": " + hit;
    }
  }
  return "";
}

}  // namespace jenga::planners::testing
