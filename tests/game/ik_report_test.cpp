// game::ik_report by its properties: every solution reaches the pose by FK,
// the nearest is where the arm is (after unwrapping), collisions are named,
// unreachable and non-rigid poses are told apart, Newton-Raphson is seeded.
#include "game/lab/ik_report.h"

#include <gtest/gtest.h>

#include <numbers>

#include "planners/arm_spheres.h"
#include "planners/collision_world.h"
#include "robots/kinematics.h"
#include "robots/model_io.h"

namespace jenga::game {
namespace {

// the closed form is exact up to rounding in a few trig calls (rad + m)
constexpr double kPoseTol = 1e-9;
// a solution "is" a configuration when the joints agree to this (rad):
// acos/atan2 rounding near branch points, far below any real difference
constexpr double kSameConfigTol = 1e-6;
constexpr double kInflation = 0.001;  // m, as the lab's checker (margin / 2)

struct Fixture {
  const ArmModel& model = default_arm_model();
  planners::ArmSpheres spheres = planners::build_arm_spheres(model, "stick");
  Eigen::Isometry3d X_FT = model.tool("stick").X_FT;
  // a generic configuration within the limits, away from singularities
  JointVector q_arm = (JointVector() << -0.3, -0.8, 1.1, -0.5, 0.7, 0.2).finished();

  IkReportInput input_for(const JointVector& q_pose, const JointVector& q_current) const {
    IkReportInput in;
    in.X_BT = fk(model, q_pose, X_FT);
    in.X_FT = X_FT;
    in.q_current = q_current;
    in.q_seed = q_current;
    return in;
  }
};

TEST(IkReport, EverySolutionReachesThePoseAndTheNearestIsWhereTheArmIs) {
  Fixture f;
  const planners::CollisionWorld empty;
  const planners::ArmChecker checker(f.spheres, Eigen::Isometry3d::Identity(), empty, kInflation);
  IkReportInput in = f.input_for(f.q_arm, f.q_arm);
  in.q_seed = f.q_arm + JointVector::Constant(0.1);
  const IkReport r = ik_report(f.model, checker, in);
  ASSERT_EQ(r.status, IkStatus::kOk) << r.message;
  ASSERT_FALSE(r.solutions.empty());
  EXPECT_LE(r.solutions.size(), 8u);
  EXPECT_FALSE(r.only_singular);
  EXPECT_GE(r.closed_form_microseconds, 0.0);
  for (const IkReportSolution& s : r.solutions) {
    EXPECT_LT(pose_error(in.X_BT, fk(f.model, s.q, f.X_FT)), kPoseTol);
    EXPECT_TRUE(s.in_limits);
    EXPECT_TRUE(s.collision_free) << s.collision;
    EXPECT_TRUE(s.collision.empty());
    EXPECT_NEAR(s.distance_from_current, (s.q - in.q_current).norm(), 1e-12);
  }
  ASSERT_TRUE(r.nearest);
  ASSERT_LT(*r.nearest, r.solutions.size());
  EXPECT_LT((r.solutions[*r.nearest].q - f.q_arm).norm(), kSameConfigTol);
  for (const IkReportSolution& s : r.solutions)
    EXPECT_GE(s.distance_from_current, r.solutions[*r.nearest].distance_from_current);

  ASSERT_EQ(r.newton.status, IkStatus::kOk) << r.newton.message;
  ASSERT_TRUE(r.newton.q);
  EXPECT_LT(r.newton.error, kPoseTol);
  EXPECT_LT(pose_error(in.X_BT, fk(f.model, *r.newton.q, f.X_FT)), kPoseTol);
  EXPECT_EQ(r.newton.start, in.q_seed);
  EXPECT_GE(r.newton.iterations, 1);
}

TEST(IkReport, SolutionsAreUnwrappedTowardTheCurrentConfiguration) {
  Fixture f;
  const planners::CollisionWorld empty;
  const planners::ArmChecker checker(f.spheres, Eigen::Isometry3d::Identity(), empty, kInflation);
  // the same pose with joint 1 one turn further round (still within +-2 pi)
  JointVector q_turned = f.q_arm;
  q_turned[0] += 2 * std::numbers::pi;
  ASSERT_TRUE(f.model.within_limits(q_turned));
  const IkReport r = ik_report(f.model, checker, f.input_for(f.q_arm, q_turned));
  ASSERT_EQ(r.status, IkStatus::kOk);
  ASSERT_TRUE(r.nearest);
  EXPECT_LT((r.solutions[*r.nearest].q - q_turned).norm(), kSameConfigTol);
  EXPECT_LT(r.solutions[*r.nearest].distance_from_current, kSameConfigTol);
}

TEST(IkReport, CollidingSolutionsSayWithWhat) {
  Fixture f;
  // one box around the whole workspace: every solution touches it
  planners::ObstacleBox box;
  box.half_extents = Eigen::Vector3d::Constant(2.0);
  box.id = 7;
  box.name = "crate";
  const planners::CollisionWorld world({box}, {});
  const planners::ArmChecker checker(f.spheres, Eigen::Isometry3d::Identity(), world, kInflation);
  const IkReport r = ik_report(f.model, checker, f.input_for(f.q_arm, f.q_arm));
  ASSERT_EQ(r.status, IkStatus::kOk);
  ASSERT_FALSE(r.solutions.empty());
  for (const IkReportSolution& s : r.solutions) {
    EXPECT_FALSE(s.collision_free);
    EXPECT_NE(s.collision.find("crate"), std::string::npos) << s.collision;
  }
}

TEST(IkReport, AnUnreachablePoseSaysHowFarOutside) {
  Fixture f;
  const planners::CollisionWorld empty;
  const planners::ArmChecker checker(f.spheres, Eigen::Isometry3d::Identity(), empty, kInflation);
  IkReportInput in = f.input_for(f.q_arm, f.q_arm);
  in.X_BT.translation() = Eigen::Vector3d(2.0, 0.0, 0.5);  // the UR3 reaches about 0.5 m
  const IkReport r = ik_report(f.model, checker, in);
  EXPECT_EQ(r.status, IkStatus::kUnreachable);
  EXPECT_GT(r.distance_outside, 1.0);
  EXPECT_LT(r.distance_outside, 2.0);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(r.solutions.empty());
  EXPECT_FALSE(r.nearest);
  // Newton-Raphson runs anyway (the answer shows it beside the closed form)
  EXPECT_NE(r.newton.status, IkStatus::kOk);
  EXPECT_FALSE(r.newton.q);
  EXPECT_GT(r.newton.iterations, 0);
}

TEST(IkReport, ANonRigidPoseIsInvalidInput) {
  Fixture f;
  const planners::CollisionWorld empty;
  const planners::ArmChecker checker(f.spheres, Eigen::Isometry3d::Identity(), empty, kInflation);
  IkReportInput in = f.input_for(f.q_arm, f.q_arm);
  in.X_BT.linear() *= 2.0;
  const IkReport r = ik_report(f.model, checker, in);
  EXPECT_EQ(r.status, IkStatus::kInvalidInput);
  EXPECT_TRUE(r.solutions.empty());
  EXPECT_FALSE(r.nearest);
}

TEST(IkReport, NewtonRaphsonIsSeeded) {
  Fixture f;
  const planners::CollisionWorld empty;
  const planners::ArmChecker checker(f.spheres, Eigen::Isometry3d::Identity(), empty, kInflation);
  IkReportInput in = f.input_for(f.q_arm, JointVector::Zero());
  in.q_seed = JointVector::Constant(2.5);  // far away: restarts likely
  const IkReport a = ik_report(f.model, checker, in);
  const IkReport b = ik_report(f.model, checker, in);
  EXPECT_EQ(a.newton.status, b.newton.status);
  EXPECT_EQ(a.newton.iterations, b.newton.iterations);
  EXPECT_EQ(a.newton.restarts, b.newton.restarts);
  ASSERT_EQ(a.newton.q.has_value(), b.newton.q.has_value());
  if (a.newton.q) {
    EXPECT_EQ(*a.newton.q, *b.newton.q);
  }
}

}  // namespace
}  // namespace jenga::game
