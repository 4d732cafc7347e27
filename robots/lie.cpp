#include "robots/lie.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace jenga {

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return m;
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w, double theta) {
  // Rodrigues: I + sin t [w] + (1 - cos t) [w]^2, written out to avoid two 3x3 products
  const double s = std::sin(theta);
  const double c1 = 1.0 - std::cos(theta);
  const double x = w.x(), y = w.y(), z = w.z();
  Eigen::Matrix3d R;
  R << 1.0 - c1 * (y * y + z * z), -s * z + c1 * x * y, s * y + c1 * x * z,  //
      s * z + c1 * x * y, 1.0 - c1 * (x * x + z * z), -s * x + c1 * y * z,   //
      -s * y + c1 * x * z, s * x + c1 * y * z, 1.0 - c1 * (x * x + y * y);
  return R;
}

Eigen::Isometry3d exp_se3(const Twist& S, double theta) {
  const Eigen::Vector3d w = S.head<3>();
  const Eigen::Vector3d v = S.tail<3>();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (w.squaredNorm() < 1e-24) {
    // pure translation (prismatic)
    X.translation() = v * theta;
    return X;
  }
  // MR eq. 3.88: p = (I t + (1 - cos t)[w] + (t - sin t)[w]^2) v
  const Eigen::Matrix3d R = exp_so3(w, theta);
  const Eigen::Vector3d wxv = w.cross(v);
  const Eigen::Vector3d p =
      v * theta + (1.0 - std::cos(theta)) * wxv + (theta - std::sin(theta)) * w.cross(wxv);
  X.linear() = R;
  X.translation() = p;
  return X;
}

Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
  const double cos_theta = std::clamp((R.trace() - 1.0) * 0.5, -1.0, 1.0);
  const Eigen::Vector3d vee(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  // vee = 2 sin(theta) w: atan2 keeps theta well conditioned near 0 and pi
  const double theta = std::atan2(0.5 * vee.norm(), cos_theta);
  if (theta < 1e-6) {
    // first-order: R ~ I + [w t]
    return 0.5 * vee;
  }
  if (std::numbers::pi - theta < 1e-4) {
    // near pi the antisymmetric part vanishes: the symmetric part is
    // I + (1 - cos t)(w w^T - I), so w w^T = (sym(R) - cos t I) / (1 - cos t)
    const Eigen::Matrix3d B =
        (0.5 * (R + R.transpose()) - cos_theta * Eigen::Matrix3d::Identity()) / (1.0 - cos_theta);
    int k = 0;
    B.diagonal().maxCoeff(&k);
    Eigen::Vector3d w = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
    w.normalize();
    // the antisymmetric part is 2 sin t w: it still carries the sign
    if (w.dot(vee) < 0.0) w = -w;
    return w * theta;
  }
  return vee * (theta / (2.0 * std::sin(theta)));
}

Twist log_se3(const Eigen::Isometry3d& X) {
  // MR eq. 3.91-3.92
  const Eigen::Vector3d wt = log_so3(X.linear());
  const Eigen::Vector3d p = X.translation();
  Twist V;
  const double theta = wt.norm();
  if (theta < 1e-9) {
    V << wt, p;
    return V;
  }
  const Eigen::Matrix3d W = skew(wt / theta);
  const double half = 0.5 * theta;
  const double cot = 1.0 / std::tan(half);
  const Eigen::Matrix3d G_inv = Eigen::Matrix3d::Identity() / theta - 0.5 * W +
                                (1.0 / theta - 0.5 * cot) * W * W;
  V << wt, G_inv * p * theta;
  return V;
}

Matrix6d adjoint(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d R = X.linear();
  Matrix6d Ad = Matrix6d::Zero();
  Ad.topLeftCorner<3, 3>() = R;
  Ad.bottomRightCorner<3, 3>() = R;
  Ad.bottomLeftCorner<3, 3>() = skew(X.translation()) * R;
  return Ad;
}

Twist revolute_screw(const Eigen::Vector3d& a, const Eigen::Vector3d& p) {
  Twist S;
  S << a, -a.cross(p);
  return S;
}

Eigen::Matrix3d rpy_to_matrix(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d matrix_to_rpy(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double roll, yaw;
  if (std::abs(R(2, 0)) < 1.0 - 1e-12) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {
    // gimbal lock: put all the rotation about z into yaw
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return {roll, pitch, yaw};
}

Eigen::Isometry3d make_pose(const Eigen::Vector3d& p, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = rpy_to_matrix(rpy.x(), rpy.y(), rpy.z());
  X.translation() = p;
  return X;
}

double wrap_to_pi(double angle) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  double a = std::fmod(angle + std::numbers::pi, two_pi);
  if (a <= 0.0) a += two_pi;
  return a - std::numbers::pi;
}

}  // namespace jenga
