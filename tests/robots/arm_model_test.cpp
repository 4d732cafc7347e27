#include "robots/arm_model.h"

#include <gtest/gtest.h>

#include "robots/model_io.h"

namespace jenga {
namespace {

TEST(ArmModel, SeedToolIsTheFlangeShiftedAlongItsY) {
  // the seed's M lies 25 mm off the joint-6 axis: the tool "seed" carries that offset
  const ArmModel& m = default_arm_model();
  const Eigen::Isometry3d X_FT = m.tool("seed").X_FT;
  EXPECT_LT((X_FT.translation() - Eigen::Vector3d(0, 0.025, 0)).norm(), 1e-12);
  EXPECT_LT((X_FT.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(ArmModel, FlangeZIsTheJointSixAxis) {
  const ArmModel& m = default_arm_model();
  EXPECT_LT((m.M_flange.linear().col(2) - m.joint_axis[5]).norm(), 1e-12);
}

TEST(ArmModel, WithinLimits) {
  const ArmModel& m = default_arm_model();
  JointVector q = JointVector::Zero();
  EXPECT_TRUE(m.within_limits(q));
  q[3] = 7.0;
  EXPECT_FALSE(m.within_limits(q));
  q[3] = std::nan("");
  EXPECT_FALSE(m.within_limits(q));
}

}  // namespace
}  // namespace jenga
