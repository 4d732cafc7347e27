// The planner's collision model of one UR3: every link's capsules (and the
// tool's) covered by spheres, the seed's sphere test (IV.A.1) made
// conservative. Spheres are stored at the home configuration in the base
// frame, so a configuration moves them with the products of exponentials
// P_k = e^[S1]q1 ... e^[Sk]qk alone (seed IV.A.1: q_k = P_{k-1} p_k).
#pragma once

#include <array>
#include <vector>

#include "robots/arm_model.h"

namespace jenga::planners {

// bodies of one arm: 0 base, 1..6 the links moved by joints 1..i, 7 the tool
constexpr int kNumBodies = kNumJoints + 2;
constexpr int kToolBody = kNumJoints + 1;

// a sphere as four doubles: centre x y z, radius (flat, cache friendly)
struct Ball {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double r = 0.0;
};

struct SphereOptions {
  // a capsule of radius r is covered by spheres of radius at most
  // r + max(excess_ratio * r, min_excess): fewer spheres against a tighter fit
  double excess_ratio = 0.25;
  double min_excess = 0.002;  // m; keeps the 4 mm stick from needing 60 spheres
};

// spheres that cover the capsule a-b of radius r: centres evenly spaced by h
// along the segment, both ends included, radius sqrt(r^2 + (h/2)^2). Any point
// of the capsule lies within r of its nearest axis point t, and t within h/2
// of a centre along the axis, orthogonally, so it lies inside that sphere.
std::vector<Ball> cover_capsule(const Capsule& capsule, const SphereOptions& options = {});

struct Body {
  int first = 0;       // index of its first sphere in ArmSpheres::balls
  int count = 0;       // number of spheres
  int cap_first = 0;   // index of its first capsule in ArmSpheres::capsules
  int cap_count = 0;
  int joints = 0;      // number of joints that move it (0 for the base, 6 for wrist 3 and tool)
  Ball bound;          // a sphere enclosing all of the body's spheres, home base frame
  // lever[i]: ArmSpheres::lever (below) for this body's spheres alone, 0 for
  // the joints that do not move it; bounds its travel in the swept check
  std::array<double, kNumJoints> lever{};
};

// one arm's spheres. Built once per model and tool; shared by both arms.
struct ArmSpheres {
  const ArmModel* model = nullptr;
  std::array<Body, kNumBodies> bodies;
  std::vector<Ball> balls;  // at q = 0, in the base frame
  // the capsules themselves, at q = 0 in the base frame: self-collision is
  // tested on them exactly (segment-segment distance), since neighbouring
  // links sit millimetres apart where the spheres' excess would touch
  std::vector<Capsule> capsules;
  std::vector<double> capsule_half_length;  // |b - a| / 2, fixed by the rigid link
  std::vector<Eigen::Vector3d> capsule_mid;  // (a + b) / 2, at q = 0 in the base frame
  // lever[i]: an upper bound, over every configuration, on the distance of any
  // sphere centre moved by joint i from joint i's axis. Built from the chain of
  // joint points p_i -> p_{i+1} -> ... -> centre, whose legs are each fixed in
  // one rigid link, so the triangle inequality gives a configuration-free bound.
  std::array<double, kNumJoints> lever{};
  // non-adjacent body pairs that are checked for self-collision: those whose
  // capsules do not touch at q = 0
  std::vector<std::array<int, 2>> self_pairs;
  // joint i's axis is +-e_k (every UR3 joint): axis_index[i] = k; -1 for any
  // other axis. Saves body_frames the search per call.
  std::array<int, kNumJoints> axis_index{-1, -1, -1, -1, -1, -1};
};

// builds the spheres of `model` with tool `tool_name` plus optional capsules
// attached to the flange (e.g. a carried block), in the flange frame
ArmSpheres build_arm_spheres(const ArmModel& model, const std::string& tool_name,
                             const std::vector<Capsule>& attached = {},
                             const SphereOptions& options = {});

// the products of exponentials X_WB P_k for k = 0..6: body b moves with frame
// [bodies[b].joints]. A faster form of robots/ fk for the collision check:
// rotations by Rodrigues on unit axes, no 4x4 products.
struct BodyFrames {
  std::array<Eigen::Matrix3d, kNumJoints + 1> R;
  std::array<Eigen::Vector3d, kNumJoints + 1> p;
  Eigen::Vector3d apply(int k, const Eigen::Vector3d& x) const { return R[k] * x + p[k]; }
};
BodyFrames body_frames(const ArmModel& model, const Eigen::Isometry3d& X_WB, const JointVector& q);
// the same frames, bit for bit, with the axis search done once (ArmSpheres::axis_index)
BodyFrames body_frames(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB, const JointVector& q);

// per body, a bound on how far any of its points (sphere centres, capsule
// axes) travels along a straight joint path from the configuration of `f`
// that moves joint i by at most D[i]:
//   G_B = sum_i D_i min(lever_i(B), dist_i(B) + sum_{j>i} D_j lever_j(B))
// dist_i(B) is the distance of B's bound centre from axis i at f plus the
// bound's radius, so every point of B lies within it of the axis; along the
// path it changes only through joints j > i (joints <= i move the point and
// the axis together), by at most sum_{j>i} D_j lever_j(B). The speed bound
// sum_i |qd_i| dist_i integrates to G_B (travel_bound_at, per body). 0 for the base.
std::array<double, kNumBodies> body_travel_bound(const ArmSpheres& arm, const BodyFrames& f, const JointVector& D);

// squared distance between the segments p1-q1 and p2-q2 (Ericson, Real-Time
// Collision Detection 5.1.9)
double segment_distance2(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                         const Eigen::Vector3d& q2);

// the world spheres of one arm at q
std::vector<Ball> world_balls(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB,
                              const JointVector& q);

// the bound on sphere-centre travel along the straight segment dq (seed IV.A.2
// made safe): sum_i |dq_i| lever_i. Along a straight joint segment every
// centre's speed is at most sum_i |qd_i| lever_i, since joint i turns it about
// an axis at most lever_i away; integrating gives this bound.
double travel_bound(const ArmSpheres& arm, const JointVector& dq);

// a tighter bound for the segment a -> a + dq, from the actual distances at a:
// the distance of a centre from axis i, measured in link i's frame, changes
// only through joints j > i, by at most sum_{j>i} |dq_j| lever_j along the
// segment, so the speed bound sum_i |qd_i| dist_i integrates to
//   sum_i |dq_i| min(lever_i, dist_i(a) + sum_{j>i} |dq_j| lever_j)
double travel_bound_at(const ArmSpheres& arm, const JointVector& a, const JointVector& dq);

}  // namespace jenga::planners
