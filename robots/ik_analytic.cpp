// Closed-form IK for the UR3 geometry (seed III.B.2: we return every solution
// and choose on purpose rather than at random). The derivation works in a
// basis with ex along the parallel axes 2-4 and ez along joint 1:
//   R(q) = Rz(q1) Rx(q2 + q3 + q4) Rz(q5) Rx(q6) R_M
//   - q1 from the wrist point (axes 5 and 6 meet there), whose ex-offset from
//     joint 1 is fixed: c1 Px + s1 Py = d
//   - q5 from the joint-6 axis direction: cos q5 = u(q1) . a6(q)
//   - q6 and q2+q3+q4 from the remaining rotation
//   - q2, q3, q4 from the planar 3R chain in the (ey, ez) plane.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "robots/ik.h"
#include "robots/kinematics.h"
#include "robots/lie.h"

namespace jenga {

namespace {

constexpr double kParallelTol = 1e-9;    // structural checks on unit axes
constexpr double kAcosSlack = 1e-10;     // clamp acos arguments this close to +-1 (rounding)
constexpr double kDuplicateTol = 1e-9;   // rad, branches closer than this are one
constexpr double kWristEpsilon = 1e-12;  // |sin q5| below this: q6 is free (exact singularity)
// |sin q5| below this: q5 from its sine and cosine, not from acos (see there); rare
// enough (uniform random q5: 6 poses in 10^5) that the usual path keeps acos, a call cheaper
constexpr double kWristAccurate = 1e-4;
constexpr double kShoulderScale = 0.1;  // m, turns the shoulder reach into a factor near 1

double angle_of(const Eigen::Vector2d& v) {
  return std::atan2(v.y(), v.x());
}

// angles here come from atan2/acos sums within a few pi: loops beat fmod
double wrap_small(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  while (a > std::numbers::pi) a -= two_pi;
  while (a <= -std::numbers::pi) a += two_pi;
  return a;
}

// true if every joint's limits hold the whole circle (-pi, pi]: then wrapping
// into (-pi, pi] is all wrap_into_limits does (the UR3: +-2 pi everywhere)
bool limits_cover_circle(const ArmModel& model) {
  for (const JointLimits& lim : model.limits)
    if (!(lim.lower <= -std::numbers::pi && lim.upper >= std::numbers::pi)) return false;
  return true;
}

// wraps q into (-pi, pi], then into the limits by multiples of 2 pi; false if impossible
bool wrap_into_limits(const ArmModel& model, JointVector& q) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  for (int i = 0; i < kNumJoints; ++i) {
    double a = wrap_small(q[i]);
    const JointLimits& lim = model.limits[i];
    while (a < lim.lower) a += two_pi;
    while (a > lim.upper) a -= two_pi;
    if (a < lim.lower) return false;
    q[i] = a;
  }
  return true;
}

// the second branch of +-acos(x) is the same angle when acos(x) is 0 or pi
bool branch_is_duplicate(double acos_value) {
  return acos_value < kDuplicateTol || std::numbers::pi - acos_value < kDuplicateTol;
}

// R <- R Rx(c, s) and R <- R Rz(c, s): column rotations, 12 products instead of 27
void post_rot_x(Eigen::Matrix3d& R, double c, double s) {
  const Eigen::Vector3d y = R.col(1), z = R.col(2);
  R.col(1) = c * y + s * z;
  R.col(2) = -s * y + c * z;
}
void post_rot_z(Eigen::Matrix3d& R, double c, double s) {
  const Eigen::Vector3d x = R.col(0), y = R.col(1);
  R.col(0) = c * x + s * y;
  R.col(1) = -s * x + c * y;
}

// at a wrist singularity phi = q2 + q3 + q4 is free along with q6: the change of
// phi that brings the elbow (links l1, l2) within reach of the wrist point's
// offset C from joint 2 in the arm plane, whose last link L3 turns with phi;
// 0 if already in reach (or in reach for no phi)
double phi_shift_into_reach(double Cy, double Cz, double phi, const Eigen::Vector2d& L3, double l1,
                            double l2) {
  // the elbow reaches W2 = C - R(phi) L3 when |l1 - l2| <= |W2| <= l1 + l2, and
  // |W2|^2 = c^2 + l3^2 - 2 c l3 cos(theta), theta = phi + angle(L3) - angle(C)
  const double c = std::hypot(Cy, Cz), l3 = L3.norm();
  if (!(c > 0.0 && l3 > 0.0)) return 0.0;  // |W2| does not depend on phi
  const double lo = (c * c + l3 * l3 - (l1 + l2) * (l1 + l2)) / (2.0 * c * l3);
  const double hi = (c * c + l3 * l3 - (l1 - l2) * (l1 - l2)) / (2.0 * c * l3);
  // out of reach for every phi (the slack: a target reached only stretched or
  // folded, where rounding alone can put lo above 1)
  if (lo > 1.0 + kAcosSlack || hi < -1.0 - kAcosSlack || lo > hi) return 0.0;
  const double theta = wrap_small(phi + angle_of(L3) - std::atan2(Cz, Cy));
  const double cos_theta = std::cos(theta);
  if (cos_theta >= lo && cos_theta <= hi) return 0.0;
  // the nearest end of the reachable arc |theta| in [acos(hi), acos(lo)]
  const double bound = std::acos(std::clamp(cos_theta > hi ? hi : lo, -1.0, 1.0));
  return std::copysign(bound, theta) - theta;
}

}  // namespace

AnalyticIk::AnalyticIk(const ArmModel& model) : model_(model) {
  const auto& a = model.joint_axis;
  const auto& p = model.joint_point;
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("analytic IK: model is not UR-like: ") + what);
  };
  require(std::abs(a[0].dot(a[1])) < kParallelTol, "joint 2 not perpendicular to joint 1");
  require((a[2] - a[1]).norm() < kParallelTol && (a[3] - a[1]).norm() < kParallelTol,
          "joints 2, 3, 4 not parallel (same direction)");
  require(a[4].cross(a[0]).norm() < kParallelTol, "joint 5 not parallel to joint 1 at home");
  require(a[5].cross(a[1]).norm() < kParallelTol, "joint 6 not parallel to joint 2 at home");
  require((p[0] - p[0].dot(a[0]) * a[0]).norm() < kParallelTol,
          "joint 1 axis does not pass through the base origin");
  sign5_ = a[4].dot(a[0]) > 0 ? 1.0 : -1.0;
  sign6_ = a[5].dot(a[1]) > 0 ? 1.0 : -1.0;

  const Eigen::Vector3d ex = a[1], ez = a[0], ey = ez.cross(ex);
  B_.col(0) = ex;
  B_.col(1) = ey;
  B_.col(2) = ez;

  // the wrist point: where the joint-5 axis (through p5 along ez) meets joint 6 (through p6 along
  // ex)
  const Eigen::Vector3d p5 = B_.transpose() * p[4], p6 = B_.transpose() * p[5];
  require(std::abs(p5.y() - p6.y()) < kParallelTol, "axes 5 and 6 do not intersect");
  const Eigen::Vector3d w0(p5.x(), p5.y(), p6.z());  // local coordinates of the wrist point

  // the flange must lie on the joint-6 axis with z along it
  const Eigen::Vector3d f = B_.transpose() * model.M_flange.translation();
  require(std::abs(f.y() - w0.y()) < kParallelTol && std::abs(f.z() - w0.z()) < kParallelTol,
          "flange not on the joint-6 axis");
  d6_ = f.x() - w0.x();  // along ex (the home joint-6 direction)
  R_MF_ = B_.transpose() * model.M_flange.linear() * B_;
  B_RMF_t_ = B_ * R_MF_.transpose();
  d_ = w0.x();

  auto yz = [](const Eigen::Vector3d& v) { return Eigen::Vector2d(v.y(), v.z()); };
  const Eigen::Vector3d p2 = B_.transpose() * p[1], p3 = B_.transpose() * p[2],
                        p4 = B_.transpose() * p[3];
  J2_ = yz(p2);
  L1_ = yz(p3 - p2);
  L2_ = yz(p4 - p3);
  L3_ = yz(w0 - p4);
  l1_ = L1_.norm();
  l2_ = L2_.norm();
  require(l1_ > 0 && l2_ > 0, "degenerate upper arm or forearm");
  delta_ = angle_of(L2_) - angle_of(L1_);
  cos_delta_ = std::cos(delta_);
  sin_delta_ = std::sin(delta_);
  for (int i = 0; i < kNumJoints; ++i) p_local_[i] = B_.transpose() * p[i];
  M_local_.linear() = R_MF_;
  M_local_.translation() = f;
}

Eigen::Isometry3d AnalyticIk::fk_local(const JointVector& q) const {
  // X = prod_i [R_i, (I - R_i) p_i] M, every R_i about ex (joints 2, 3, 4, 6) or ez (1, 5)
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  const double sign[kNumJoints] = {1.0, 1.0, 1.0, 1.0, sign5_, sign6_};
  for (int i = 0; i < kNumJoints; ++i) {
    const double c = std::cos(q[i]), s = sign[i] * std::sin(q[i]);
    const Eigen::Vector3d& p = p_local_[i];
    Eigen::Vector3d Rp;  // R_i p
    if (i == 0 || i == 4) {
      Rp << c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z();
      t += R * (p - Rp);
      post_rot_z(R, c, s);
    } else {
      Rp << p.x(), c * p.y() - s * p.z(), s * p.y() + c * p.z();
      t += R * (p - Rp);
      post_rot_x(R, c, s);
    }
  }
  Eigen::Isometry3d X;
  X.linear() = R * M_local_.linear();
  X.translation() = R * M_local_.translation() + t;
  return X;
}

AnalyticIkResult AnalyticIk::solve(const Eigen::Isometry3d& X_BT, const Eigen::Isometry3d& X_FT,
                                   const AnalyticIkOptions& options) const {
  AnalyticIkResult out;
  solve_into(X_BT, X_FT, options, out);
  return out;
}

void AnalyticIk::solve_into(const Eigen::Isometry3d& X_BT, const Eigen::Isometry3d& X_FT,
                            const AnalyticIkOptions& options, AnalyticIkResult& out) const {
  out.status = IkStatus::kOk;
  out.solutions.clear();  // keeps its capacity: no allocation in a hot loop
  out.distance_outside = 0.0;
  out.only_singular = false;
  out.message.clear();
  if (!is_valid_pose(X_BT) || !is_valid_pose(X_FT)) {
    out.status = IkStatus::kInvalidInput;
    out.message = "target pose is not finite or not a rigid transform";
    return;
  }
  const Eigen::Isometry3d X_BF = X_BT * X_FT.inverse();
  const Eigen::Matrix3d W = B_.transpose() * (X_BF.linear() * B_RMF_t_);
  // the joint-6 axis now, and the wrist point behind the flange along it
  const Eigen::Vector3d a6 = W.col(0);
  const Eigen::Vector3d P = B_.transpose() * X_BF.translation() - d6_ * a6;

  double best_violation = std::numeric_limits<double>::infinity();
  const double r = std::hypot(P.x(), P.y());
  // (with the acos slack: a wrist centre on the cylinder, up to rounding, is reached)
  if (r < std::abs(d_) * (1.0 - kAcosSlack)) {
    out.status = IkStatus::kUnreachable;
    out.distance_outside = std::abs(d_) - r;
    out.message = "wrist centre is " + std::to_string(out.distance_outside * 1e3) +
                  " mm too close to the joint-1 axis";
    return;
  }
  // q1 = psi +- acos(d / r); sines and cosines by angle sums, trig only for the angles
  const double psi = std::atan2(P.y(), P.x());
  const double cpsi = P.x() / r, spsi = P.y() / r;
  const double ca1 = std::clamp(d_ / r, -1.0, 1.0), sa1 = std::sqrt(1.0 - ca1 * ca1);
  const double acos1 = std::acos(ca1);

  // the flange target in the basis, for the check of each solution
  Eigen::Isometry3d X_local = Eigen::Isometry3d::Identity();
  if (options.verify_fk) {
    X_local.linear() = B_.transpose() * X_BF.linear() * B_;
    X_local.translation() = B_.transpose() * X_BF.translation();
  }
  // shoulder factor: the wrist point's reach in the arm plane (r sin(acos(d/r)))
  const double shoulder = r * sa1 / kShoulderScale;

  out.solutions.reserve(8);
  // with limits that hold the whole circle, wrapping into (-pi, pi] is all that
  // wrap_into_limits does: each joint is wrapped where its angle is made
  const bool cover_circle = limits_cover_circle(model_);
  bool all_singular = true;
  const int n1 = branch_is_duplicate(acos1) ? 1 : 2;
  for (int b1 = 0; b1 < n1; ++b1) {
    const double sgn1 = b1 ? -1.0 : 1.0;
    const double q1 = wrap_small(psi + sgn1 * acos1);
    const double c1 = cpsi * ca1 - spsi * sgn1 * sa1, s1 = spsi * ca1 + cpsi * sgn1 * sa1;
    // A = Rz(q1)^T W = Rx(phi) Rz(a5) Rx(a6): only its first row and one
    // product A v are needed, so A itself is never formed
    const Eigen::RowVector3d A0 = c1 * W.row(0) + s1 * W.row(1);
    auto A_times = [&](const Eigen::Vector3d& v) {
      const Eigen::Vector3d Wv = W * v;
      return Eigen::Vector3d(c1 * Wv.x() + s1 * Wv.y(), -s1 * Wv.x() + c1 * Wv.y(), Wv.z());
    };
    const double c5 = std::clamp(A0(0), -1.0, 1.0);
    double acos5 = std::acos(c5), sin5 = std::sqrt(1.0 - c5 * c5);
    if (sin5 < kWristAccurate) {
      // near the wrist singularity acos loses half the digits (an error of
      // eps / sin5 in q5, which turns the flange by as much): take q5 from
      // the sine instead, row x of A being (c5, -s5 c6, s5 s6)
      sin5 = std::hypot(A0(1), A0(2));
      acos5 = std::atan2(sin5, c5);
    }
    // the wrist point with joint 1 undone, in the arm plane (its y and z)
    const double Ey = -s1 * P.x() + c1 * P.y(), Ez = P.z();
    const int n5 = branch_is_duplicate(acos5) ? 1 : 2;
    // the q5 = +alpha5 branch fixes q6 and phi = q2 + q3 + q4; the -alpha5
    // branch has q6 + pi and phi + pi, since Rz(a) Rx(b) = Rx(pi) Rz(-a) Rx(b + pi):
    // one atan2 each per q1 branch instead of per q5 branch
    double c6, s6;
    const bool wrist_singular = sin5 < kWristEpsilon;
    if (wrist_singular) {
      // wrist singularity: axes 4 and 6 line up, the orientation fixes only
      // phi + q6 (q5 = 0) or phi - q6 (q5 = pi); start from the requested q6
      c6 = std::cos(sign6_ * options.wrist_singular_q6);
      s6 = std::sin(sign6_ * options.wrist_singular_q6);
    } else {
      // row x of A is (c5, -s5 c6, s5 s6)
      const double x6 = -A0(1) / sin5, y6 = A0(2) / sin5;
      const double n = std::sqrt(x6 * x6 + y6 * y6);
      c6 = x6 / n;
      s6 = y6 / n;
    }
    double alpha6_pos = std::atan2(s6, c6);
    // Rx(phi) = A Rx(-a6) Rz(-a5): only its second column is needed, A Rx(-a6) Rz(-a5) e_y
    const Eigen::Vector3d bm_col1 = A_times(Eigen::Vector3d(sin5, c6 * c5, -s6 * c5));
    double cphi_pos = bm_col1.y(), sphi_pos = bm_col1.z();
    double phi_pos = std::atan2(sphi_pos, cphi_pos);
    if (wrist_singular) {
      // phi also places the wrist point (by R(phi) L3): if the elbow cannot
      // reach it there, move phi (and q6 against it) to the nearest phi where it can
      const double dphi = phi_shift_into_reach(Ey - J2_.x(), Ez - J2_.y(), phi_pos, L3_, l1_, l2_);
      if (dphi != 0.0) {
        phi_pos = wrap_small(phi_pos + dphi);
        alpha6_pos = wrap_small(alpha6_pos + (c5 > 0 ? -dphi : dphi));
        cphi_pos = std::cos(phi_pos);
        sphi_pos = std::sin(phi_pos);
      }
    }
    for (int b5 = 0; b5 < n5; ++b5) {
      const double alpha5 = b5 ? -acos5 : acos5;
      const double flip = b5 ? -1.0 : 1.0;
      const double alpha6 = b5 ? wrap_small(alpha6_pos + std::numbers::pi) : alpha6_pos;
      const double cphi = flip * cphi_pos, sphi = flip * sphi_pos;
      const double phi = b5 ? wrap_small(phi_pos + std::numbers::pi) : phi_pos;
      const double q5 = wrap_small(sign5_ * alpha5), q6 = wrap_small(sign6_ * alpha6);

      // planar 3R: E = J2 + R(q2) L1 + R(q2+q3) L2 + R(phi) L3
      const double W2y = (Ey - J2_.x()) - (cphi * L3_.x() - sphi * L3_.y());
      const double W2z = (Ez - J2_.y()) - (sphi * L3_.x() + cphi * L3_.y());
      const double w2_sq = W2y * W2y + W2z * W2z;
      const double c3 = (w2_sq - l1_ * l1_ - l2_ * l2_) / (2.0 * l1_ * l2_);
      if (std::abs(c3) > 1.0 + kAcosSlack) {
        const double w2 = std::sqrt(w2_sq);
        const double violation = c3 > 0 ? w2 - (l1_ + l2_) : std::abs(l1_ - l2_) - w2;
        best_violation = std::min(best_violation, violation);
        continue;
      }
      const double c3c = std::clamp(c3, -1.0, 1.0);
      const double acos3 = std::acos(c3c), sin3 = std::sqrt(1.0 - c3c * c3c);
      const double singularity = std::min({sin5, sin3, shoulder});
      const bool singular = singularity < kSingularFactor;
      const int n3 = branch_is_duplicate(acos3) ? 1 : 2;
      for (int b3 = 0; b3 < n3; ++b3) {
        const double sgn3 = b3 ? -1.0 : 1.0;
        const double q3 = sgn3 * acos3 - delta_;
        // R(q3) with q3 = +-acos3 - delta, by angle sums
        const double cq3 = c3c * cos_delta_ + sgn3 * sin3 * sin_delta_;
        const double sq3 = sgn3 * sin3 * cos_delta_ - c3c * sin_delta_;
        const double Vy = L1_.x() + (cq3 * L2_.x() - sq3 * L2_.y());
        const double Vz = L1_.y() + (sq3 * L2_.x() + cq3 * L2_.y());
        // q2 turns V onto W2
        const double q2 = std::atan2(Vy * W2z - Vz * W2y, Vy * W2y + Vz * W2z);
        const double q4 = phi - q2 - q3;
        // built in place (the storage is reserved), dropped again if rejected
        IkSolution& sol = out.solutions.emplace_back();
        sol.q[0] = q1;
        sol.q[1] = wrap_small(q2);
        sol.q[2] = wrap_small(q3);
        sol.q[3] = wrap_small(q4);
        sol.q[4] = q5;
        sol.q[5] = q6;
        if (!cover_circle && !wrap_into_limits(model_, sol.q)) {
          out.solutions.pop_back();
          continue;
        }
        if (options.verify_fk) {
          sol.residual = pose_error(X_local, fk_local(sol.q));
          if (!(sol.residual <= options.fk_tolerance)) {
            out.solutions.pop_back();
            continue;
          }
        }
        sol.singularity = singularity;
        sol.singular = singular;
        all_singular = all_singular && singular;
        if (options.compute_sigma_min)
          sol.sigma_min = min_singular_value(jacobian_space(model_, sol.q));
      }
    }
  }
  if (out.solutions.empty()) {
    out.status = IkStatus::kUnreachable;
    out.distance_outside = std::isfinite(best_violation) ? std::max(best_violation, 0.0) : 0.0;
    out.message = "target is " + std::to_string(out.distance_outside * 1e3) +
                  " mm outside the reach of the elbow";
    return;
  }
  out.only_singular = all_singular;
  if (out.only_singular) out.message = "every solution is singular";
}

}  // namespace jenga
