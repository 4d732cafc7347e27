#include "planners/cartesian.h"

#include <gtest/gtest.h>

#include "bench/planning_problems.h"
#include "planners/motion_validator.h"
#include "robots/kinematics.h"
#include "robots/model_io.h"

namespace jenga::planners {
namespace {

// the trajectory between IK samples 1 mm apart is a cubic through them: its
// tool position stays within this of the straight line
constexpr double kLineTol = 2e-4;  // m
constexpr double kExactIk = 1e-9;  // m, closed-form IK verified by FK to 1e-9

struct Pusher {
  bench::GameArms arms{default_arm_model()};
  std::vector<ObstacleBox> boxes = scene_boxes();
  const Eigen::Isometry3d X_WB = pusher_base();
  const Eigen::Isometry3d X_FT = arms.X_FT(bench::Arm::kPusher);
};

double distance_to_line(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = (b - a).normalized();
  const Eigen::Vector3d v = p - a;
  return (v - v.dot(d) * d).norm();
}

// the push: 4 cm along the stick from the pre-push pose of level 9, the pushed
// block removed from the obstacles (the stick touches it by design)
TEST(Cartesian, PushAlongTheStickIsStraightAndCollisionFree) {
  Pusher p;
  const bench::ArmPose pose = bench::pre_push(SceneBoxesDef{}, 9, 1);
  std::vector<ObstacleBox> boxes;
  for (const ObstacleBox& b : p.boxes)
    if (b.id != 9 * 3 + 1) boxes.push_back(b);
  const CollisionWorld world(boxes, {});
  const auto q0 = bench::solve_pose(p.arms, pose, world, 0.001);
  ASSERT_TRUE(q0);
  const ArmChecker checker(p.arms.pusher, p.X_WB, world, 0.001);
  const SphereMotionValidator motion(checker, 0.002);
  CartesianOptions o;
  o.speed = 0.02;  // the push speed of DESIGN.md's probe
  const CartesianResult r = plan_tool_offset(p.arms.model, p.X_WB, p.X_FT, *q0, {0, 0, 0.04}, &checker, &motion, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.samples, 41);  // 1 mm resolution
  EXPECT_EQ(r.path.front(), *q0);
  const Eigen::Vector3d a = pose.X_WT.translation();
  const Eigen::Vector3d b = a + pose.X_WT.linear().col(2) * 0.04;
  const Eigen::Isometry3d X_end = p.X_WB * fk(p.arms.model, r.path.back(), p.X_FT);
  EXPECT_LT((X_end.translation() - b).norm(), kExactIk);
  // along the timed trajectory the tool stays on the line, orientation fixed
  const Trajectory& t = r.trajectory;
  for (int k = 0; k <= 400; ++k) {
    const Eigen::Isometry3d X = p.X_WB * fk(p.arms.model, t.sample(t.duration() * k / 400).q, p.X_FT);
    EXPECT_LT(distance_to_line(X.translation(), a, b), kLineTol);
    EXPECT_LT((X.linear() - pose.X_WT.linear()).norm(), 1e-3);
  }
  EXPECT_LE(t.limit_ratio(p.arms.model), 1.0 + 1e-9);
  // 4 cm at 2 cm/s peak, with ramps: a little over 2 s
  EXPECT_GT(t.duration(), 2.0);
  EXPECT_LT(t.duration(), 3.0);
}

TEST(Cartesian, IntoTheTowerIsACollision) {
  Pusher p;
  const CollisionWorld world(p.boxes, {});
  const auto q0 = bench::solve_pose(p.arms, bench::pre_push(SceneBoxesDef{}, 9, 1), world, 0.001);
  ASSERT_TRUE(q0);
  const ArmChecker checker(p.arms.pusher, p.X_WB, world, 0.001);
  const SphereMotionValidator motion(checker, 0.002);
  const CartesianResult r = plan_tool_offset(p.arms.model, p.X_WB, p.X_FT, *q0, {0, 0, 0.04}, &checker, &motion);
  EXPECT_EQ(r.status, CartesianStatus::kCollision);
  EXPECT_GT(r.failed_sample, 0);
  EXPECT_NE(r.message.find("collision"), std::string::npos);
}

TEST(Cartesian, OutOfReachFails) {
  Pusher p;
  JointVector q0;
  q0 << 0.3, -0.8, 1.2, -0.4, 1.2, 0.2;
  const CartesianResult r = plan_tool_offset(p.arms.model, p.X_WB, p.X_FT, q0, {0.0, 0.0, 0.6}, nullptr, nullptr);
  EXPECT_EQ(r.status, CartesianStatus::kUnreachable) << r.message;
  EXPECT_GT(r.failed_sample, 1);
  EXPECT_EQ(static_cast<int>(r.path.size()), r.failed_sample);
}

// a line between two poses on either side of the wrist singularity (q5 = 0)
TEST(Cartesian, CrossingTheWristSingularityFails) {
  Pusher p;
  JointVector qa;
  qa << 0.3, -0.8, 1.2, -0.4, 0.15, 0.2;
  JointVector qb = qa;
  qb[4] = -0.15;
  const Eigen::Isometry3d X_b = p.X_WB * fk(p.arms.model, qb, p.X_FT);
  const CartesianResult r = plan_cartesian(p.arms.model, p.X_WB, p.X_FT, qa, X_b, nullptr, nullptr);
  EXPECT_TRUE(r.status == CartesianStatus::kSingular || r.status == CartesianStatus::kJump) << r.message;
  EXPECT_GT(r.failed_sample, 0);
}

TEST(Cartesian, JointLimitFails) {
  Pusher p;
  JointVector q0;
  q0 << 0.3, -0.8, 1.2, -0.4, 1.2, 2 * M_PI - 0.01;  // joint 6 at its upper limit
  // turning the tool about its own axis drives joint 6 further
  const Eigen::Isometry3d X0 = p.X_WB * fk(p.arms.model, q0, p.X_FT);
  Eigen::Isometry3d X1 = X0;
  X1.linear() = X0.linear() * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const CartesianResult r1 = plan_cartesian(p.arms.model, p.X_WB, p.X_FT, q0, X1, nullptr, nullptr);
  X1.linear() = X0.linear() * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const CartesianResult r2 = plan_cartesian(p.arms.model, p.X_WB, p.X_FT, q0, X1, nullptr, nullptr);
  // one of the two directions hits the limit, the other is fine
  EXPECT_TRUE((r1.status == CartesianStatus::kJointLimit) != (r2.status == CartesianStatus::kJointLimit))
      << r1.message << " / " << r2.message;
  EXPECT_TRUE(r1.ok() || r2.ok());
}

TEST(Cartesian, BadInput) {
  Pusher p;
  JointVector q = JointVector::Zero();
  q[2] = std::nan("");
  EXPECT_EQ(plan_tool_offset(p.arms.model, p.X_WB, p.X_FT, q, {0, 0, 0.01}, nullptr, nullptr).status,
            CartesianStatus::kInvalidInput);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.linear() *= 2.0;
  EXPECT_EQ(plan_cartesian(p.arms.model, p.X_WB, p.X_FT, JointVector::Zero(), bad, nullptr, nullptr).status,
            CartesianStatus::kInvalidInput);
}

}  // namespace
}  // namespace jenga::planners
