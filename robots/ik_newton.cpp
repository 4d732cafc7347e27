// The seed's Newton-Raphson IK (III.A-B): with the space twist V_s that takes
// the current pose to the target in unit time, [V_s] = log(X_target X(q)^-1),
// iterate q += J_s(q)^-1 V_s until ||V_s|| < eps. Robust additions: damped
// least squares when J_s is near singular, a cap on the step, and seeded
// random restarts when an attempt runs out of iterations.
#include <cmath>
#include <numbers>

#include <Eigen/LU>

#include "robots/ik.h"
#include "robots/kinematics.h"
#include "robots/lie.h"

namespace jenga {

const char* to_string(IkStatus s) {
  switch (s) {
    case IkStatus::kOk: return "ok";
    case IkStatus::kUnreachable: return "unreachable";
    case IkStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

double pose_error(const Eigen::Isometry3d& X_a, const Eigen::Isometry3d& X_b) {
  return log_se3(X_a.inverse() * X_b).norm();
}

bool is_valid_pose(const Eigen::Isometry3d& X) {
  if (!X.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = X.linear();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0.0;
}

JointVector unwrap_near(const ArmModel& model, const JointVector& q, const JointVector& q_near) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  JointVector out = q;
  for (int i = 0; i < kNumJoints; ++i) {
    // the 2 pi shift of q[i] nearest q_near[i] that stays within the limits
    const double k = std::round((q_near[i] - q[i]) / two_pi);
    for (double dk : {0.0, -1.0, 1.0}) {
      const double a = q[i] + (k + dk) * two_pi;
      if (a >= model.limits[i].lower && a <= model.limits[i].upper) {
        out[i] = a;
        break;
      }
    }
  }
  return out;
}

std::optional<size_t> nearest_solution(const ArmModel& model, std::vector<IkSolution>& solutions,
                                       const JointVector& q_near) {
  std::optional<size_t> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < solutions.size(); ++i) {
    solutions[i].q = unwrap_near(model, solutions[i].q, q_near);
    const double d = (solutions[i].q - q_near).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

NewtonIkResult ik_newton(const ArmModel& model, const Eigen::Isometry3d& X_BT,
                         const Eigen::Isometry3d& X_FT, const JointVector& q_start,
                         std::mt19937_64& rng, const NewtonIkOptions& options) {
  NewtonIkResult out;
  if (!is_valid_pose(X_BT) || !is_valid_pose(X_FT) || !q_start.allFinite()) {
    out.status = IkStatus::kInvalidInput;
    out.message = "target pose or start configuration is not finite";
    return out;
  }
  std::uniform_real_distribution<double> uniform(-std::numbers::pi, std::numbers::pi);
  // the flange target: iterate on the flange so J_s needs no tool adjoint
  const Eigen::Isometry3d X_BF_goal = X_BT * X_FT.inverse();
  JointVector q = q_start;
  for (int attempt = 0; attempt <= options.max_restarts; ++attempt) {
    if (attempt > 0) {
      for (int i = 0; i < kNumJoints; ++i) q[i] = uniform(rng);
      ++out.restarts;
    }
    for (int it = 0; it < options.max_iterations; ++it) {
      const Twist V = log_se3(X_BF_goal * fk_flange(model, q).inverse());
      if (V.norm() < options.tolerance) {
        // wrap into the limits, keeping the joints near the start where possible
        for (int i = 0; i < kNumJoints; ++i) q[i] = wrap_to_pi(q[i]);
        q = unwrap_near(model, q, q_start);
        out.solution.q = q;
        out.solution.residual = pose_error(X_BT, fk(model, q, X_FT));
        const Jacobian J = jacobian_space(model, q);
        out.solution.sigma_min = min_singular_value(J);
        out.solution.singular = out.solution.sigma_min < kSingularSigma;
        out.status = IkStatus::kOk;
        return out;
      }
      ++out.iterations;
      const Jacobian J = jacobian_space(model, q);
      const Eigen::PartialPivLU<Jacobian> lu(J);
      JointVector dq;
      if (std::abs(lu.determinant()) > 1e-9) {
        dq = lu.solve(V);  // the seed's step, J^-1 V
      } else {
        // damped least squares: dq = J^T (J J^T + lambda^2 I)^-1 V
        const Matrix6d JJt = J * J.transpose() + options.damping * options.damping * Matrix6d::Identity();
        dq = J.transpose() * JJt.ldlt().solve(V);
      }
      const double biggest = dq.cwiseAbs().maxCoeff();
      if (!(biggest <= options.max_step)) dq *= options.max_step / biggest;
      if (!dq.allFinite()) break;
      q += dq;
    }
  }
  out.status = IkStatus::kUnreachable;
  out.message = "no solution found within " + std::to_string(options.max_iterations) +
                " iterations x " + std::to_string(options.max_restarts + 1) + " attempts";
  return out;
}

}  // namespace jenga
