#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "robots/ik.h"
#include "robots/kinematics.h"
#include "robots/lie.h"
#include "robots/model_io.h"

namespace jenga {
namespace {

// FK of every solution must reproduce the target to this (rad + m): the
// closed form is exact up to rounding in a handful of trig calls
constexpr double kPoseTol = 1e-9;
// a solution "is" the original configuration when every joint agrees to this,
// modulo 2 pi (acos/atan2 rounding near the branch points)
constexpr double kSameConfigTol = 1e-6;
constexpr int kSamples = 10000;

JointVector random_q(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
  return q;
}

bool same_mod_2pi(const JointVector& a, const JointVector& b, double tol) {
  for (int i = 0; i < kNumJoints; ++i)
    if (std::abs(wrap_to_pi(a[i] - b[i])) > tol) return false;
  return true;
}

TEST(AnalyticIk, EverySolutionReproducesThePoseAndTheOriginalIsAmongThem) {
  const ArmModel& model = default_arm_model();
  const AnalyticIk ik(model);
  std::mt19937_64 rng(20261212);
  int found_original = 0, total_solutions = 0;
  for (const char* tool_name : {"flange", "seed", "stick"}) {
    const ToolDef& tool = model.tool(tool_name);
    for (int n = 0; n < kSamples; ++n) {
      const JointVector q = random_q(rng);
      const Eigen::Isometry3d X = fk(model, q, tool.X_FT);
      const AnalyticIkResult r = ik.solve(X, tool.X_FT);
      ASSERT_EQ(r.status, IkStatus::kOk) << "q = " << q.transpose();
      ASSERT_LE(r.solutions.size(), 8u);
      bool original = false;
      for (const IkSolution& s : r.solutions) {
        EXPECT_LT(pose_error(X, fk(model, s.q, tool.X_FT)), kPoseTol);
        EXPECT_TRUE(model.within_limits(s.q));
        original = original || same_mod_2pi(s.q, q, kSameConfigTol);
      }
      total_solutions += static_cast<int>(r.solutions.size());
      found_original += original;
      EXPECT_TRUE(original) << "q = " << q.transpose() << " tool " << tool_name;
    }
  }
  RecordProperty("mean_solutions", std::to_string(double(total_solutions) / (3 * kSamples)));
  EXPECT_EQ(found_original, 3 * kSamples);
}

TEST(AnalyticIk, FindsExactlyTheSolutionsThatNewtonFindsFromManyStarts) {
  // an independent count: Newton-Raphson from many random starts, clustered
  // modulo 2 pi, must find the same set of solutions as the closed form
  const ArmModel& model = default_arm_model();
  const AnalyticIk ik(model);
  std::mt19937_64 rng(31);
  int eight = 0;
  constexpr int kPoses = 40, kStarts = 400;
  for (int n = 0; n < kPoses; ++n) {
    const JointVector q = random_q(rng);
    const Eigen::Isometry3d X = fk_flange(model, q);
    const AnalyticIkResult r = ik.solve(X, Eigen::Isometry3d::Identity());
    if (r.solutions.front().singularity < 0.01) continue;  // clusters blur near singularities
    std::vector<JointVector> newton;
    NewtonIkOptions opt;
    opt.max_restarts = 0;
    for (int k = 0; k < kStarts; ++k) {
      const NewtonIkResult nr =
          ik_newton(model, X, Eigen::Isometry3d::Identity(), random_q(rng), rng, opt);
      if (nr.status != IkStatus::kOk) continue;
      bool known = false;
      for (const JointVector& s : newton)
        known = known || same_mod_2pi(s, nr.solution.q, kSameConfigTol);
      if (!known) newton.push_back(nr.solution.q);
    }
    EXPECT_EQ(newton.size(), r.solutions.size()) << "q = " << q.transpose();
    for (const JointVector& s : newton) {
      bool matched = false;
      for (const IkSolution& a : r.solutions)
        matched = matched || same_mod_2pi(a.q, s, kSameConfigTol);
      EXPECT_TRUE(matched) << "newton found " << s.transpose() << " which the closed form missed";
    }
    eight += r.solutions.size() == 8;
  }
  EXPECT_GT(eight, 0);  // the sample includes poses with all eight branches
}

TEST(AnalyticIk, FarPoseIsUnreachableWithDistance) {
  const ArmModel& model = default_arm_model();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << 1.5, 0.0, 0.3;
  const AnalyticIkResult r = AnalyticIk(model).solve(X, Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, IkStatus::kUnreachable);
  EXPECT_TRUE(r.solutions.empty());
  // the reach of the elbow is about l1 + l2 = 0.457 m from the shoulder; a point
  // 1.5 m out is at least 0.8 m beyond it
  EXPECT_GT(r.distance_outside, 0.8);
  EXPECT_LT(r.distance_outside, 1.5);
}

TEST(AnalyticIk, PoseInsideTheJointOneCylinderIsUnreachable) {
  const ArmModel& model = default_arm_model();
  // the wrist point (where axes 5 and 6 meet) must stay 0.11 m off the joint-1
  // axis; with the home orientation it sits 0.0841 m behind the flange along
  // -a6, so a flange at (-0.0841, 0, 0.4) puts it on the axis
  Eigen::Isometry3d X = model.M_flange;
  X.translation() << -0.0841, 0.0, 0.4;
  const AnalyticIkResult r = AnalyticIk(model).solve(X, Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, IkStatus::kUnreachable);
  EXPECT_NEAR(r.distance_outside, 0.11, 1e-9);
}

TEST(AnalyticIk, HomePoseHasOnlySingularSolutions) {
  // straight up: the elbow is stretched, the wrist point is on the shoulder's
  // cylinder and joints 2, 3, 4, 6 are parallel (seed III.B.3)
  const ArmModel& model = default_arm_model();
  const AnalyticIkResult r = AnalyticIk(model).solve(model.M_flange, Eigen::Isometry3d::Identity());
  ASSERT_EQ(r.status, IkStatus::kOk);
  ASSERT_FALSE(r.solutions.empty());
  EXPECT_TRUE(r.only_singular);
  for (const IkSolution& s : r.solutions) EXPECT_TRUE(s.singular);
}

TEST(AnalyticIk, WristSingularPoseIsSolvedAndMarked) {
  const ArmModel& model = default_arm_model();
  JointVector q;
  q << 0.3, -1.0, 1.4, -0.2, 0.0, 0.5;  // q5 = 0: axes 4 and 6 line up
  const Eigen::Isometry3d X = fk_flange(model, q);
  const AnalyticIkResult r = AnalyticIk(model).solve(X, Eigen::Isometry3d::Identity());
  ASSERT_EQ(r.status, IkStatus::kOk);
  bool some_singular = false;
  for (const IkSolution& s : r.solutions) {
    EXPECT_LT(pose_error(X, fk_flange(model, s.q)), kPoseTol);
    some_singular = some_singular || s.singular;
  }
  EXPECT_TRUE(some_singular);
}

// at q5 = 0 or pi (and within rounding of it) q4 and q6 turn about parallel
// axes: the orientation fixes only q2 + q3 + q4 -+ q6, while q2 + q3 + q4 also
// places the wrist point. Seeded configurations there, through the tools: each
// pose must be solved (a q6 for which the elbow reaches), every solution exact
TEST(AnalyticIk, EveryWristSingularPoseIsSolved) {
  const ArmModel& model = default_arm_model();
  const AnalyticIk ik(model);
  std::mt19937_64 rng(7);
  constexpr int kPerCase = 500;
  const double q5_values[] = {0.0, std::numbers::pi, -std::numbers::pi, 1e-9,
                              std::numbers::pi - 1e-9};
  int singular_marked = 0, poses = 0;
  for (const char* tool_name : {"flange", "stick"}) {
    const ToolDef& tool = model.tool(tool_name);
    for (const double q5 : q5_values) {
      for (int n = 0; n < kPerCase; ++n) {
        JointVector q = random_q(rng);
        q[4] = q5;
        const Eigen::Isometry3d X = fk(model, q, tool.X_FT);
        for (const double q6_request : {0.0, 2.0}) {
          AnalyticIkOptions options;
          options.wrist_singular_q6 = q6_request;
          const AnalyticIkResult r = ik.solve(X, tool.X_FT, options);
          ASSERT_EQ(r.status, IkStatus::kOk)
              << "q = " << q.transpose() << " tool " << tool_name << ": " << r.message;
          for (const IkSolution& s : r.solutions) {
            EXPECT_LT(pose_error(X, fk(model, s.q, tool.X_FT)), kPoseTol)
                << "q = " << q.transpose();
            EXPECT_TRUE(model.within_limits(s.q));
            singular_marked += s.singular;
          }
          ++poses;
        }
      }
    }
  }
  EXPECT_GE(singular_marked, poses);  // at least one marked solution a pose
}

// joints on multiples of pi/4 put many poses on a boundary at once (wrist
// singular, elbow stretched or folded, wrist centre on the joint-1 cylinder),
// where rounding alone must not make a reachable pose "unreachable"
TEST(AnalyticIk, ConfigurationsOnTheQuarterPiGridAreSolved) {
  const ArmModel& model = default_arm_model();
  const AnalyticIk ik(model);
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> eighth(-4, 4);
  for (int n = 0; n < 3000; ++n) {
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) q[i] = eighth(rng) * std::numbers::pi / 4;
    const Eigen::Isometry3d X = fk_flange(model, q);
    const AnalyticIkResult r = ik.solve(X, Eigen::Isometry3d::Identity());
    ASSERT_EQ(r.status, IkStatus::kOk) << "q = " << q.transpose() << ": " << r.message;
    for (const IkSolution& s : r.solutions)
      EXPECT_LT(pose_error(X, fk_flange(model, s.q)), kPoseTol) << "q = " << q.transpose();
  }
}

TEST(AnalyticIk, NearestSolutionPicksTheClosestConfiguration) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 rng(7);
  const AnalyticIk ik(model);
  for (int n = 0; n < 200; ++n) {
    const JointVector q = random_q(rng);
    AnalyticIkResult r = ik.solve(fk_flange(model, q), Eigen::Isometry3d::Identity());
    ASSERT_EQ(r.status, IkStatus::kOk);
    const auto best = nearest_solution(model, r.solutions, q);
    ASSERT_TRUE(best.has_value());
    EXPECT_LT((r.solutions[*best].q - q).norm(), kSameConfigTol * kNumJoints);
  }
}

TEST(AnalyticIk, RejectsNonFiniteTarget) {
  const ArmModel& model = default_arm_model();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation().x() = std::nan("");
  EXPECT_EQ(AnalyticIk(model).solve(X, Eigen::Isometry3d::Identity()).status,
            IkStatus::kInvalidInput);
}

TEST(AnalyticIk, RejectsModelWithoutUrStructure) {
  ArmModel model = default_arm_model();
  model.joint_axis[2] = Eigen::Vector3d::UnitY();  // joint 3 no longer parallel to joint 2
  EXPECT_THROW(AnalyticIk{model}, std::invalid_argument);
}

}  // namespace
}  // namespace jenga
