#include "planners/rrt_connect.h"

#include <gtest/gtest.h>

#include <random>

#include "bench/planning_problems.h"
#include "planners/motion_validator.h"
#include "planners/scene_boxes.h"
#include "robots/model_io.h"

namespace jenga::planners {
namespace {

// a configuration-space test world: a shell around the goal, free inside a
// ball of radius 0.3 and outside 0.6 (the goal is enclosed), or a wall
class ShellChecker final : public ValidityChecker {
 public:
  explicit ShellChecker(JointVector centre) : c_(centre) {}
  bool is_valid(const JointVector& q) const override {
    count_check();
    const double d = (q - c_).norm();
    return d < 0.3 || d > 0.6;
  }

 private:
  JointVector c_;
};

// a plain discrete motion check at 0.01 rad steps, for the C-space tests
class StepMotion final : public MotionValidator {
 public:
  explicit StepMotion(const ValidityChecker& c) : c_(c) {}
  bool check_motion(const JointVector& a, const JointVector& b) const override {
    count_motion();
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
    for (int k = 1; k <= n; ++k)
      if (!c_.is_valid(a + (b - a) * (double(k) / n))) return false;
    return true;
  }

 private:
  const ValidityChecker& c_;
};

TEST(RrtConnect, AllValidSolvesDirectly) {
  AllValidChecker c;
  AllValidMotion m;
  std::mt19937_64 rng(1);
  const JointVector a = JointVector::Zero(), b = JointVector::Constant(1.0);
  const RrtResult r = rrt_connect(a, b, c, m, {}, rng);
  ASSERT_EQ(r.status, RrtStatus::kSolved);
  ASSERT_EQ(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), a);  // endpoints exact, bit for bit
  EXPECT_EQ(r.path.back(), b);
  EXPECT_EQ(r.stats.iterations, 0);
}

TEST(RrtConnect, GrowsTreesWhenTheDirectSegmentIsOff) {
  AllValidChecker c;
  AllValidMotion m;
  std::mt19937_64 rng(1);
  RrtOptions o;
  o.try_direct = false;
  o.range = 0.3;
  const JointVector a = JointVector::Constant(-1.0), b = JointVector::Constant(1.0);
  const RrtResult r = rrt_connect(a, b, c, m, o, rng);
  ASSERT_EQ(r.status, RrtStatus::kSolved);
  EXPECT_GT(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), a);
  EXPECT_EQ(r.path.back(), b);
  for (size_t i = 1; i < r.path.size(); ++i) EXPECT_LE((r.path[i] - r.path[i - 1]).norm(), o.range + 1e-12);
  EXPECT_GE(r.stats.iterations, 1);
  EXPECT_GE(r.stats.start_tree_nodes + r.stats.goal_tree_nodes, static_cast<int>(r.path.size()));
  EXPECT_GT(r.stats.motions, 0u);
}

TEST(RrtConnect, EnclosedGoalGivesNoPath) {
  const JointVector goal = JointVector::Constant(0.5);
  ShellChecker c(goal);
  StepMotion m(c);
  std::mt19937_64 rng(3);
  RrtOptions o;
  o.max_iterations = 300;
  const RrtResult r = rrt_connect(JointVector::Constant(-1.5), goal, c, m, o, rng);
  EXPECT_EQ(r.status, RrtStatus::kNoPath);
  EXPECT_EQ(r.stats.iterations, 300);
  EXPECT_TRUE(r.path.empty());
  EXPECT_STREQ(to_string(r.status), "no path within the iteration budget");
}

// a goal set whose nearest member is enclosed: the plan reaches another one
TEST(RrtConnect, GoalSetReachesTheConnectedGoal) {
  const JointVector enclosed = JointVector::Constant(0.5);
  ShellChecker c(enclosed);
  StepMotion m(c);
  std::mt19937_64 rng(4);
  RrtOptions o;
  o.max_iterations = 2000;
  const JointVector far = JointVector::Constant(-2.0);
  const RrtResult r = rrt_connect(JointVector::Constant(-0.5), std::vector<JointVector>{enclosed, far}, c, m, o, rng);
  ASSERT_EQ(r.status, RrtStatus::kSolved);
  EXPECT_EQ(r.goal_index, 1);
  EXPECT_EQ(r.path.back(), far);
}

TEST(RrtConnect, InvalidEndpointsAreReported) {
  const JointVector centre = JointVector::Zero();
  ShellChecker c(centre);
  StepMotion m(c);
  std::mt19937_64 rng(3);
  JointVector in_shell = centre;
  in_shell[0] = 0.45;
  EXPECT_EQ(rrt_connect(in_shell, JointVector::Constant(2.0), c, m, {}, rng).status, RrtStatus::kStartInvalid);
  EXPECT_EQ(rrt_connect(JointVector::Constant(2.0), in_shell, c, m, {}, rng).status, RrtStatus::kGoalInvalid);
}

// the game scene: same seed, same plan; each segment passes the motion validator
TEST(RrtConnect, SameSeedSamePlanInTheGameScene) {
  // a fixed game problem: from the pusher's park pose into level 9
  const bench::GameArms arms(default_arm_model());
  const std::vector<ObstacleBox> boxes = scene_boxes();
  const std::vector<bench::Problem> problems = bench::game_problems(arms, boxes, 0.001);
  ASSERT_GE(problems.size(), 20u);
  const bench::Problem& p = problems[1];
  const CollisionWorld world = bench::problem_world(arms, boxes, p);
  const ArmChecker checker(arms.spheres(p.arm), bench::GameArms::base(p.arm), world, 0.001);
  const SphereMotionValidator motion(checker, 0.002);
  const JointVector a = p.start, b = p.goal;
  RrtOptions o;
  o.try_direct = false;
  std::vector<JointVector> first;
  for (int rep = 0; rep < 2; ++rep) {
    std::mt19937_64 rng(77);
    const RrtResult r = rrt_connect(a, b, checker, motion, o, rng);
    ASSERT_EQ(r.status, RrtStatus::kSolved);
    for (size_t i = 1; i < r.path.size(); ++i) EXPECT_TRUE(motion.check_motion(r.path[i - 1], r.path[i]));
    if (rep == 0) {
      first = r.path;
    } else {
      ASSERT_EQ(first.size(), r.path.size());
      for (size_t i = 0; i < first.size(); ++i) EXPECT_EQ(first[i], r.path[i]);
    }
  }
}

// the hierarchical motion check answers as the discrete one, so RRT-Connect
// grows the same trees: same seed, bit-identical plans on every game problem,
// with and without the direct segment; and it needs far fewer collision queries
TEST(RrtConnect, HierarchicalMotionCheckGivesTheDiscretePlans) {
  const bench::GameArms arms(default_arm_model());
  const std::vector<ObstacleBox> boxes = scene_boxes();
  const std::vector<bench::Problem> problems = bench::game_problems(arms, boxes, 0.001);
  ASSERT_GE(problems.size(), 20u);
  uint64_t checks[2] = {0, 0};
  for (const bench::Problem& p : problems) {
    const CollisionWorld world = bench::problem_world(arms, boxes, p);
    const ArmChecker checker(arms.spheres(p.arm), bench::GameArms::base(p.arm), world, 0.001);
    const SphereMotionValidator discrete(checker, 0.002, MotionCheck::kDiscrete);
    const SphereMotionValidator fast(checker, 0.002, MotionCheck::kHierarchical);
    for (const bool direct : {true, false}) {
      RrtOptions o;
      o.try_direct = direct;
      std::mt19937_64 rng_a(31), rng_b(31);
      const RrtResult a = rrt_connect(p.start, p.goal, checker, discrete, o, rng_a);
      const RrtResult b = rrt_connect(p.start, p.goal, checker, fast, o, rng_b);
      ASSERT_EQ(a.status, b.status) << p.name;
      EXPECT_EQ(a.stats.iterations, b.stats.iterations) << p.name;
      EXPECT_EQ(a.stats.motions, b.stats.motions) << p.name;
      ASSERT_EQ(a.path.size(), b.path.size()) << p.name;
      for (size_t i = 0; i < a.path.size(); ++i) EXPECT_EQ(a.path[i], b.path[i]) << p.name;
      checks[0] += a.stats.checks;
      checks[1] += b.stats.checks;
    }
  }
  EXPECT_LT(checks[1], checks[0] / 2);
}

}  // namespace
}  // namespace jenga::planners
