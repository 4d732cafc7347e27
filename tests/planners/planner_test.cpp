#include "planners/planner.h"

#include <gtest/gtest.h>

#include "bench/planning_problems.h"
#include "fine_check.h"
#include "planners/motion_validator.h"
#include "robots/kinematics.h"
#include "robots/model_io.h"

namespace jenga::planners {
namespace {

constexpr double kLimitSlack = 1e-9;  // relative: the profiles touch the limits exactly
constexpr double kExactIk = 1e-9;     // m / rad: the closed form is verified by FK to this

std::vector<double> vec(const JointVector& q) { return {q.data(), q.data() + kNumJoints}; }

struct Fixture : ::testing::Test {
  bench::GameArms arms{default_arm_model()};
  std::vector<ObstacleBox> boxes = scene_boxes();
  std::vector<bench::Problem> problems = bench::game_problems(arms, boxes, 0.001);

  PlanRequest request(const bench::Problem& p) const {
    PlanRequest r;
    r.arm = {&arms.model, bench::GameArms::base(p.arm), p.arm == bench::Arm::kPusher ? "stick" : "suction", {}};
    r.start = vec(p.start);
    r.goal = JointGoal{vec(p.goal)};
    r.obstacles = bench::problem_boxes(boxes, p.pushed_block);
    if (p.other_q) {
      const bench::Arm other = p.arm == bench::Arm::kPusher ? bench::Arm::kStacker : bench::Arm::kPusher;
      r.other_arms.push_back({&arms.spheres(other), bench::GameArms::base(other), *p.other_q, "other"});
    }
    return r;
  }
};

// every game problem: solved, collision-free under the independent fine check
// (brute force, uninflated spheres, 10x denser than the motion validator),
// endpoints exact, limits respected
TEST_F(Fixture, GameProblemsAreSolvedSafely) {
  ASSERT_GE(problems.size(), 20u);
  for (const bench::Problem& p : problems) {
    const PlanRequest req = request(p);
    const PlanResult r = plan(req);
    ASSERT_TRUE(r.ok()) << p.name << ": " << r.message;
    const Trajectory& t = r.trajectory;
    EXPECT_EQ(t.sample(0.0).q, p.start) << p.name;
    EXPECT_EQ(t.sample(t.duration()).q, p.goal) << p.name;
    EXPECT_EQ(t.sample(t.duration()).qd, JointVector::Zero());
    EXPECT_LE(t.limit_ratio(arms.model), 1.0 + kLimitSlack) << p.name;
    for (const TrajectoryKnot& k : t.knots()) EXPECT_TRUE(arms.model.within_limits(k.q));
    EXPECT_DOUBLE_EQ(r.duration, t.duration());
    EXPECT_GT(r.stats.checks, 0u);
    // the other arm, if any, by its spheres at rest
    std::vector<Ball> others;
    if (p.other_q) {
      const bench::Arm other = p.arm == bench::Arm::kPusher ? bench::Arm::kStacker : bench::Arm::kPusher;
      others = world_balls(arms.spheres(other), bench::GameArms::base(other), *p.other_q);
    }
    EXPECT_EQ(testing::fine_check_trajectory(arms.spheres(p.arm), req.arm.X_WB, req.obstacles, t, req.options.margin, others), "")
        << p.name;
  }
}

TEST_F(Fixture, SameSeedSamePlan) {
  PlanRequest req = request(problems[1]);
  req.options.seed = 123;
  const PlanResult a = plan(req), b = plan(req);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a.trajectory.knots().size(), b.trajectory.knots().size());
  for (size_t i = 0; i < a.trajectory.knots().size(); ++i) {
    EXPECT_EQ(a.trajectory.knots()[i].q, b.trajectory.knots()[i].q);
    EXPECT_EQ(a.trajectory.knots()[i].t, b.trajectory.knots()[i].t);
  }
  EXPECT_EQ(a.stats.rrt.iterations, b.stats.rrt.iterations);
  EXPECT_EQ(a.stats.checks, b.stats.checks);
}

TEST_F(Fixture, PoseGoalReachesAFreeIkSolutionExactly) {
  const bench::ArmPose pose = bench::pre_push(SceneBoxesDef{}, 9, 0);
  PlanRequest req = request(problems[0]);
  req.goal = PoseGoal{pose.X_WT};
  const PlanResult r = plan(req);
  ASSERT_TRUE(r.ok()) << r.message << " " << r.goal_q.transpose();
  EXPECT_GE(r.stats.ik_solutions, r.stats.ik_free_solutions);
  EXPECT_GE(r.stats.ik_free_solutions, 1);
  const Eigen::Isometry3d X = req.arm.X_WB * fk(arms.model, r.goal_q, arms.X_FT(bench::Arm::kPusher));
  EXPECT_LT(pose_error(X, pose.X_WT), kExactIk);
  EXPECT_EQ(r.trajectory.sample(r.duration).q, r.goal_q);
}

TEST_F(Fixture, TypedErrorsNameTheField) {
  const PlanRequest good = request(problems[0]);
  PlanRequest r = good;
  r.start.pop_back();
  PlanResult res = plan(r);
  EXPECT_EQ(res.status, PlanStatus::kInvalidInput);
  EXPECT_EQ(res.message, "start: expected 6 joint angles, got 5");

  r = good;
  std::get<JointGoal>(r.goal).q[3] = std::nan("");
  res = plan(r);
  EXPECT_EQ(res.status, PlanStatus::kInvalidInput);
  EXPECT_EQ(res.message, "goal.q[3]: not finite");

  r = good;
  r.arm.tool = "hammer";
  EXPECT_EQ(plan(r).message, "arm.tool: unknown tool 'hammer'");
  r = good;
  r.arm.model = nullptr;
  EXPECT_EQ(plan(r).status, PlanStatus::kInvalidInput);
  r = good;
  r.options.margin = 0.0;
  EXPECT_EQ(plan(r).message, "options.margin: must be positive");
  r = good;
  r.obstacles[3].half_extents.x() = -1.0;
  EXPECT_EQ(plan(r).message, "obstacles[3].half_extents: must be finite and >= 0");
  r = good;
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = INFINITY;
  r.goal = PoseGoal{bad};
  EXPECT_EQ(plan(r).message, "goal.X_WT: not a finite rigid transform");
}

TEST_F(Fixture, CollisionAndReachFailuresAreTyped) {
  const PlanRequest good = request(problems[0]);
  PlanRequest r = good;
  JointVector down = JointVector::Zero();
  down[1] = 2.0;  // the straight arm into the table
  r.start = vec(down);
  PlanResult res = plan(r);
  EXPECT_EQ(res.status, PlanStatus::kStartInCollision);
  EXPECT_NE(res.message.find("table"), std::string::npos) << res.message;
  EXPECT_EQ(res.collision.kind, CollisionReport::Kind::kBox);

  r = good;
  r.goal = JointGoal{vec(down)};
  res = plan(r);
  EXPECT_EQ(res.status, PlanStatus::kGoalInCollision);
  EXPECT_NE(res.message.find("goal in collision"), std::string::npos);

  r = good;
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 2.0, 0.0, 0.3;
  r.goal = PoseGoal{far};
  res = plan(r);
  EXPECT_EQ(res.status, PlanStatus::kGoalUnreachable);
  EXPECT_NE(res.message.find("outside the workspace"), std::string::npos);

  // a pose inside a block: every IK solution collides
  r = good;
  r.goal = PoseGoal{bench::tool_frame(Eigen::Vector3d(0, 0, bench::level_z(SceneBoxesDef{}, 9)), Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ())};
  res = plan(r);
  EXPECT_EQ(res.status, PlanStatus::kGoalInCollision) << res.message;
}

// with no iterations a problem whose straight segment is blocked gives "no path"
TEST_F(Fixture, ExhaustedBudgetIsNoPath) {
  PlanRequest r = request(problems[1]);
  r.options.max_iterations = 0;
  const PlanResult res = plan(r);
  EXPECT_EQ(res.status, PlanStatus::kNoPath);
  EXPECT_EQ(res.stats.rrt.iterations, 0);
  EXPECT_NE(res.message.find("within 0 iterations"), std::string::npos) << res.message;
  EXPECT_TRUE(res.trajectory.empty());
}

}  // namespace
}  // namespace jenga::planners
