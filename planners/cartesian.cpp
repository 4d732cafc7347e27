#include "planners/cartesian.h"

#include <cmath>

#include "robots/ik.h"
#include "robots/kinematics.h"
#include "robots/lie.h"

namespace jenga::planners {

namespace {

// the rotation part of the arc parameter u is weighted as a 0.1 m lever, so a
// rotation of 0.1 rad counts like 1 cm of travel in the timing
constexpr double kAngleWeight = 0.1;  // m per rad

CartesianResult fail(CartesianResult r, CartesianStatus s, int sample, const std::string& why) {
  r.status = s;
  r.failed_sample = sample;
  r.message = std::string(to_string(s)) + " at sample " + std::to_string(sample) + " of " +
              std::to_string(r.samples) + ": " + why;
  return r;
}

}  // namespace

const char* to_string(CartesianStatus s) {
  switch (s) {
    case CartesianStatus::kOk: return "ok";
    case CartesianStatus::kInvalidInput: return "invalid input";
    case CartesianStatus::kUnreachable: return "unreachable";
    case CartesianStatus::kJointLimit: return "joint limit";
    case CartesianStatus::kSingular: return "singularity";
    case CartesianStatus::kJump: return "joint jump";
    case CartesianStatus::kCollision: return "collision";
  }
  return "unknown";
}

CartesianResult plan_cartesian(const ArmModel& model, const Eigen::Isometry3d& X_WB,
                               const Eigen::Isometry3d& X_FT, const JointVector& q_start,
                               const Eigen::Isometry3d& X_WT_goal, const ValidityChecker* checker,
                               const MotionValidator* motion, const CartesianOptions& options) {
  CartesianResult r;
  if (!q_start.allFinite()) return fail(r, CartesianStatus::kInvalidInput, 0, "start joints not finite");
  if (!is_valid_pose(X_WT_goal)) return fail(r, CartesianStatus::kInvalidInput, 0, "goal pose not rigid or not finite");
  if (!(options.step > 0.0) || !(options.angle_step > 0.0))
    return fail(r, CartesianStatus::kInvalidInput, 0, "step and angle_step must be positive");

  const Eigen::Isometry3d X_WT0 = X_WB * fk(model, q_start, X_FT);
  const Eigen::Vector3d p0 = X_WT0.translation(), p1 = X_WT_goal.translation();
  const Eigen::Quaterniond r0(X_WT0.linear()), r1(X_WT_goal.linear());
  const double dist = (p1 - p0).norm();
  const double angle = r0.angularDistance(r1);
  const int n = std::max(1, static_cast<int>(std::max(std::ceil(dist / options.step), std::ceil(angle / options.angle_step))));
  r.samples = n + 1;

  const AnalyticIk ik(model);
  const Eigen::Isometry3d X_BW = X_WB.inverse();
  r.path.push_back(q_start);
  r.u.push_back(0.0);
  if (checker && !checker->is_valid(q_start)) return fail(r, CartesianStatus::kCollision, 0, "start in collision");
  // det J_s is the product of the arm's singular factors (for this geometry
  // sin q3, sin q5 and the shoulder term): a sign change between two samples
  // means the line crossed a singularity between them, even if neither sample
  // came near it
  double det_prev = jacobian_space(model, q_start).determinant();
  for (int k = 1; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
    X_WT.linear() = r0.slerp(s, r1).toRotationMatrix();
    X_WT.translation() = p0 + s * (p1 - p0);
    if (k == n) X_WT = X_WT_goal;
    const AnalyticIkResult sol = ik.solve(X_BW * X_WT, X_FT);
    if (sol.solutions.empty()) return fail(r, CartesianStatus::kUnreachable, k, "no IK solution");
    // each solution shifted by 2 pi per joint toward the previous sample, with
    // no regard for the limits (a limit in the way must show as a limit)
    const JointVector& prev = r.path.back();
    int best = -1;
    double best_d = 1e300;
    JointVector best_q;
    for (size_t j = 0; j < sol.solutions.size(); ++j) {
      JointVector q = sol.solutions[j].q;
      for (int i = 0; i < kNumJoints; ++i) q[i] = prev[i] + wrap_to_pi(q[i] - prev[i]);
      const double d = (q - prev).norm();
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(j);
        best_q = q;
      }
    }
    const IkSolution& q = sol.solutions[best];
    const double jump = (best_q - prev).cwiseAbs().maxCoeff();
    if (jump > options.max_joint_step)
      return fail(r, CartesianStatus::kJump, k, "a joint moves " + std::to_string(jump) + " rad in one sample (a branch change)");
    if (!model.within_limits(best_q)) return fail(r, CartesianStatus::kJointLimit, k, "a joint leaves its limits");
    if (q.sigma_min < options.min_sigma)
      return fail(r, CartesianStatus::kSingular, k, "sigma_min " + std::to_string(q.sigma_min) + " below " + std::to_string(options.min_sigma));
    const double det = jacobian_space(model, best_q).determinant();
    if (det * det_prev < 0.0)
      return fail(r, CartesianStatus::kSingular, k, "the line crosses a singularity (det J_s changes sign)");
    det_prev = det;
    if (motion && !motion->check_motion(prev, best_q))
      return fail(r, CartesianStatus::kCollision, k, "segment in collision");
    if (!motion && checker && !checker->is_valid(best_q))
      return fail(r, CartesianStatus::kCollision, k, "sample in collision");
    r.path.push_back(best_q);
    r.u.push_back(s * (dist + kAngleWeight * angle));
  }
  const double length = r.u.back();
  if (length <= 0.0) {
    r.trajectory = time_parameterize(r.path, model, options.timing);
  } else {
    r.trajectory = time_parameterize_dense(r.path, r.u, options.speed, options.accel, model, options.timing);
  }
  return r;
}

CartesianResult plan_tool_offset(const ArmModel& model, const Eigen::Isometry3d& X_WB,
                                 const Eigen::Isometry3d& X_FT, const JointVector& q_start,
                                 const Eigen::Vector3d& displacement, const ValidityChecker* checker,
                                 const MotionValidator* motion, const CartesianOptions& options) {
  const Eigen::Isometry3d X_WT0 = X_WB * fk(model, q_start, X_FT);
  Eigen::Isometry3d X_WT1 = X_WT0;
  X_WT1.translation() += X_WT0.linear() * displacement;
  return plan_cartesian(model, X_WB, X_FT, q_start, X_WT1, checker, motion, options);
}

}  // namespace jenga::planners
