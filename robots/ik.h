// Inverse kinematics of the UR3 (seed III.B):
//  - ik_newton: the seed's Newton-Raphson with the space Jacobian,
//    theta += J_s^-1 V_s until ||V_s|| < eps, made robust with damped least
//    squares near singularities and seeded random restarts;
//  - AnalyticIk: the closed form for this geometry (axes 2-4 parallel),
//    every solution (up to 8), each checked by FK.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "robots/arm_model.h"

namespace jenga {

enum class IkStatus {
  kOk,
  kUnreachable,   // outside the workspace (analytic) or no convergence (newton)
  kInvalidInput,  // non-finite or non-rigid target
};
const char* to_string(IkStatus s);

// Newton: a solution is "singular" when the smallest singular value of J_s is
// below this: the arm loses a direction of motion there (m or rad per rad)
constexpr double kSingularSigma = 1e-3;
// closed form: singular when one of the UR arm's three determinant factors
// vanishes (det J_s is proportional to their product): |sin q5| (wrist),
// |sin| of the elbow angle (arm stretched or folded), and the wrist point's
// reach in the arm plane over 0.1 m (shoulder, wrist point over the joint-1 axis)
constexpr double kSingularFactor = 1e-3;

struct IkSolution {
  JointVector q = JointVector::Zero();
  double residual = 0.0;  // ||log(X_target^-1 FK(q))||, rad + m (0 when not verified)
  // smallest singular value of J_s at q; NaN unless computed (newton always,
  // analytic when AnalyticIkOptions::compute_sigma_min)
  double sigma_min = std::numeric_limits<double>::quiet_NaN();
  double singularity = 0.0;  // closed form: the smallest determinant factor (see above)
  bool singular = false;
};

struct AnalyticIkResult {
  IkStatus status = IkStatus::kOk;
  std::vector<IkSolution> solutions;  // distinct solutions, each checked by FK
  // when unreachable: how far outside the workspace the target is (m), the
  // smallest violation over the solution branches (wrist centre too close to
  // the joint-1 axis, or out of the elbow's reach)
  double distance_outside = 0.0;
  bool only_singular = false;  // every solution is singular (seed III.B.3)
  std::string message;
};

struct AnalyticIkOptions {
  bool verify_fk = true;  // drop any candidate whose FK misses the target by > tolerance
  double fk_tolerance = 1e-9;
  // value for joint 6 at a wrist singularity, where the orientation fixes only
  // q2 + q3 + q4 +- q6; if the elbow cannot reach with it, the nearest q6 that can
  double wrist_singular_q6 = 0.0;
  bool compute_sigma_min = false;  // an SVD of J_s per solution (about 4 us each)
};

// closed form for a UR-type arm: joint 1 vertical through the base origin, joints
// 2, 3, 4 parallel and perpendicular to joint 1, joint 5 parallel to joint 1 at home,
// joint 6 parallel to joint 2 at home, axes 5 and 6 intersecting. The constructor
// checks that the model has this structure (std::invalid_argument otherwise).
class AnalyticIk {
 public:
  explicit AnalyticIk(const ArmModel& model);
  // all solutions for the tool pose X_BT of the tool with flange offset X_FT
  AnalyticIkResult solve(const Eigen::Isometry3d& X_BT, const Eigen::Isometry3d& X_FT,
                         const AnalyticIkOptions& options = {}) const;
  // the same into `out`, reusing its storage (for loops over many poses)
  void solve_into(const Eigen::Isometry3d& X_BT, const Eigen::Isometry3d& X_FT,
                  const AnalyticIkOptions& options, AnalyticIkResult& out) const;

 private:
  const ArmModel& model_;
  Eigen::Matrix3d B_;        // columns: ex = a2, ey = ez x ex, ez = a1 (the solver's basis)
  Eigen::Matrix3d R_MF_;     // home flange rotation, in the basis
  Eigen::Matrix3d B_RMF_t_;  // B R_MF^T, folded once
  double d_ = 0.0;           // offset of the joint-5 axis plane from joint 1 along a2
  double d6_ = 0.0;          // flange distance from the 5/6 axis intersection along a6
  Eigen::Vector2d J2_, L1_, L2_, L3_;  // planar chain (y, z) of joints 2-4 to the wrist point
  double l1_ = 0.0, l2_ = 0.0, delta_ = 0.0, cos_delta_ = 1.0, sin_delta_ = 0.0;
  double sign5_ = 1.0, sign6_ = 1.0;  // a5 = sign5 a1, a6 = sign6 a2
  // FK in the solver's basis, where every axis is ex or ez: an independent
  // forward pass that checks each solution at a fraction of the PoE's cost
  Eigen::Isometry3d fk_local(const JointVector& q) const;
  std::array<Eigen::Vector3d, kNumJoints> p_local_;  // joint points in the basis
  Eigen::Isometry3d M_local_;                        // home flange in the basis
};

// among `solutions`, the index of the one nearest `q_near` (Euclidean in joint space,
// after shifting each joint by multiples of 2 pi toward q_near within the limits);
// the chosen solution is returned shifted. nullopt if `solutions` is empty.
std::optional<size_t> nearest_solution(const ArmModel& model, std::vector<IkSolution>& solutions,
                                       const JointVector& q_near);

// shifts each joint of q by multiples of 2 pi to lie nearest `q_near` within the limits
JointVector unwrap_near(const ArmModel& model, const JointVector& q, const JointVector& q_near);

struct NewtonIkOptions {
  int max_iterations = 60;   // per attempt
  int max_restarts = 30;     // random restarts after the first attempt
  double tolerance = 1e-10;  // ||V_s|| at convergence (rad and m mixed, as the seed)
  double max_step = 0.5;     // rad, largest joint change per iteration
  double damping = 1e-3;     // lambda of damped least squares near singularities
};

struct NewtonIkResult {
  IkStatus status = IkStatus::kOk;
  IkSolution solution;
  int iterations = 0;  // total over all attempts
  int restarts = 0;    // attempts after the first
  std::string message;
};

// the seed's Newton-Raphson from q_start; restarts draw from `rng`
NewtonIkResult ik_newton(const ArmModel& model, const Eigen::Isometry3d& X_BT,
                         const Eigen::Isometry3d& X_FT, const JointVector& q_start,
                         std::mt19937_64& rng, const NewtonIkOptions& options = {});

// ||log(X_a^-1 X_b)||: the pose error as one twist norm (rad + m)
double pose_error(const Eigen::Isometry3d& X_a, const Eigen::Isometry3d& X_b);
// false if X is not finite or its rotation is not orthonormal
bool is_valid_pose(const Eigen::Isometry3d& X);

}  // namespace jenga
