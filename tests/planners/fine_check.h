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

namespace jenga::planners::testing {

// brute-force distance test of a sphere against a box, by projection
inline bool ball_in_box(const Ball& b, const ObstacleBox& box) {
  const Eigen::Vector3d p = box.X_WO.inverse() * b.c;
  Eigen::Vector3d q;
  for (int i = 0; i < 3; ++i) q[i] = std::max(-box.half_extents[i], std::min(box.half_extents[i], p[i]));
  return (p - q).norm() < b.r;
}

// "" if free, else a description of the first contact
inline std::string brute_force_check(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB,
                                     const std::vector<ObstacleBox>& boxes, const JointVector& q) {
  const std::vector<Ball> w = world_balls(arm, X_WB, q);
  for (int b = 1; b < kNumBodies; ++b) {
    const Body& body = arm.bodies[b];
    for (int s = body.first; s < body.first + body.count; ++s)
      for (const ObstacleBox& box : boxes)
        if (ball_in_box(w[s], box)) return "body " + std::to_string(b) + " in " + box.name;
  }
  for (const auto& [a, b] : arm.self_pairs) {
    const Body& A = arm.bodies[a];
    const Body& B = arm.bodies[b];
    for (int i = A.first; i < A.first + A.count; ++i)
      for (int j = B.first; j < B.first + B.count; ++j)
        if ((w[i].c - w[j].c).norm() < w[i].r + w[j].r)
          return "self " + std::to_string(a) + "-" + std::to_string(b);
  }
  return "";
}

// samples the trajectory so that no sphere travels more than margin / 10
// between samples (by the joint-speed bound along the whole trajectory)
inline std::string fine_check_trajectory(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB,
                                         const std::vector<ObstacleBox>& boxes, const Trajectory& traj,
                                         double margin) {
  double vmax = 0.0;
  for (const TrajectoryKnot& k : traj.knots()) vmax = std::max(vmax, travel_bound(arm, k.qd));
  // the velocity between knots may exceed the knot velocities by a little for
  // the dense Hermite pieces; 2x covers it
  vmax = 2.0 * vmax + 1e-9;
  const double dt = 0.1 * margin / vmax;
  const int n = std::max(1, static_cast<int>(std::ceil(traj.duration() / dt)));
  for (int k = 0; k <= n; ++k) {
    const double t = traj.duration() * k / n;
    const std::string hit = brute_force_check(arm, X_WB, boxes, traj.sample(t).q);
    if (!hit.empty()) return "t=" + std::to_string(t) + ": " + hit;
  }
  return "";
}

}  // namespace jenga::planners::testing
