#include "robots/kinematics.h"

#include <Eigen/SVD>

#include "robots/lie.h"

namespace jenga {

namespace {

// running products P_k = e^[S1]q1 ... e^[Sk]qk, k = 0..6 (P_0 = I)
std::array<Eigen::Isometry3d, kNumJoints + 1> exp_products(const ArmModel& model,
                                                          const JointVector& q) {
  std::array<Eigen::Isometry3d, kNumJoints + 1> P;
  P[0] = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kNumJoints; ++i) P[i + 1] = P[i] * exp_se3(model.S_s[i], q[i]);
  return P;
}

}  // namespace

Eigen::Isometry3d fk_flange(const ArmModel& model, const JointVector& q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kNumJoints; ++i) X = X * exp_se3(model.S_s[i], q[i]);
  return X * model.M_flange;
}

Eigen::Isometry3d fk(const ArmModel& model, const JointVector& q, const Eigen::Isometry3d& X_FT) {
  return fk_flange(model, q) * X_FT;
}

LinkPoses fk_links(const ArmModel& model, const JointVector& q) {
  const auto P = exp_products(model, q);
  LinkPoses out;
  // link i is carried by joints 1..i
  for (int i = 0; i <= kNumJoints; ++i) out.X_BL[i] = P[i] * model.M_link[i];
  out.X_BF = P[kNumJoints] * model.M_flange;
  return out;
}

Jacobian jacobian_space(const ArmModel& model, const JointVector& q) {
  Jacobian J;
  Eigen::Isometry3d P = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kNumJoints; ++i) {
    // for a revolute screw, Ad_P S = [R a; p x (R a) + R v]
    const Eigen::Matrix3d R = P.linear();
    const Eigen::Vector3d w = R * model.S_s[i].head<3>();
    const Eigen::Vector3d v = R * model.S_s[i].tail<3>() + P.translation().cross(w);
    J.col(i) << w, v;
    P = P * exp_se3(model.S_s[i], q[i]);
  }
  return J;
}

Jacobian jacobian_body(const ArmModel& model, const JointVector& q, const Eigen::Isometry3d& X_FT) {
  const Eigen::Isometry3d X_BT = fk(model, q, X_FT);
  return adjoint(X_BT.inverse()) * jacobian_space(model, q);
}

double min_singular_value(const Jacobian& J) {
  Eigen::JacobiSVD<Jacobian> svd(J);
  return svd.singularValues()(kNumJoints - 1);
}

}  // namespace jenga
