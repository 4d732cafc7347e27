// The AVX2 path of ArmChecker (planners/arm_checker_avx2.cpp) against the
// scalar path: the same yes/no on every configuration, including those at
// the exact edge of contact, in worlds that reach every branch of the SIMD
// code (axis-aligned and turned boxes, the tree and the big boxes, more big
// boxes than the part bits hold, another arm).
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "bench/planning_problems.h"
#include "planners/arm_checker.h"
#include "planners/arm_checker_detail.h"
#include "planners/motion_validator.h"
#include "planners/rrt_connect.h"
#include "planners/scene_boxes.h"
#include "robots/model_io.h"

namespace jenga::planners {
namespace {

const bench::GameArms& arms() {
  static const bench::GameArms a(default_arm_model());
  return a;
}

// the game scene: table, pedestal, the 18-level tower (all axis-aligned)
CollisionWorld tower_world() {
  return CollisionWorld(scene_boxes(), {});
}

// the tower with every block turned and tilted a little (as blocks that have
// slid: the oriented-box test) and the stacker standing in a pose above it
CollisionWorld slid_world(std::mt19937_64& rng) {
  std::vector<ObstacleBox> boxes = scene_boxes();
  std::uniform_real_distribution<double> angle(-0.05, 0.05), shift(-0.003, 0.003);
  for (ObstacleBox& b : boxes) {
    if (b.id < 0) continue;  // table and pedestal stay
    b.X_WO.linear() = b.X_WO.linear() *
                      Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                      Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()).toRotationMatrix();
    b.X_WO.translation() += Eigen::Vector3d(shift(rng), shift(rng), 0.0);
  }
  JointVector q;
  q << 0.3, -1.2, 1.0, -1.4, -1.57, 0.2;
  return CollisionWorld(boxes, {{&arms().stacker, stacker_base(), q, "stacker"}});
}

// 40 large slabs around the arm (more big boxes than CollisionWorld's 31 part
// bits) among 120 small turned boxes in the tree
CollisionWorld cluttered_world(std::mt19937_64& rng) {
  std::vector<ObstacleBox> boxes;
  std::uniform_real_distribution<double> pos(-0.7, 0.7), z(0.0, 0.7), yaw(-M_PI, M_PI);
  for (int i = 0; i < 120; ++i)
    boxes.push_back(make_box({pos(rng), pos(rng), z(rng)}, {0.03, 0.02, 0.015}, yaw(rng), i,
                             "small " + std::to_string(i)));
  for (int i = 0; i < 40; ++i) {
    // slabs well away from the pusher's base at (-0.2, -0.2)
    const double a = 2 * M_PI * i / 40;
    boxes.push_back(make_box({-0.2 + 0.75 * std::cos(a), -0.2 + 0.75 * std::sin(a), z(rng)},
                             {0.3, 0.02, 0.3}, a + 0.3, 200 + i, "slab " + std::to_string(i)));
  }
  return CollisionWorld(boxes, {});
}

JointVector random_q(std::mt19937_64& rng) {
  // a little past the limits, so the limit test is exercised too
  std::uniform_real_distribution<double> u(-1.02, 1.02);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) {
    const JointLimits& l = arms().model.limits[i];
    q[i] = 0.5 * (l.lower + l.upper) + u(rng) * 0.5 * (l.upper - l.lower);
  }
  return q;
}

struct Pair {
  std::unique_ptr<ArmChecker> scalar, simd;
};
Pair checkers(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB, const CollisionWorld& world,
              double inflation) {
  Pair p{std::make_unique<ArmChecker>(arm, X_WB, world, inflation),
         std::make_unique<ArmChecker>(arm, X_WB, world, inflation)};
  p.scalar->set_path(CheckPath::kScalar);
  p.simd->set_path(CheckPath::kAvx2);
  return p;
}

#define SKIP_WITHOUT_AVX2() \
  if (!cpu_has_avx2()) GTEST_SKIP() << "this CPU has no AVX2"

TEST(ArmCheckerAvx2, PathSelection) {
  const CollisionWorld world = tower_world();
  ArmChecker c(arms().pusher, pusher_base(), world, 0.001);
  EXPECT_EQ(c.path(), best_check_path());
  c.set_path(CheckPath::kScalar);
  EXPECT_EQ(c.path(), CheckPath::kScalar);
  if (cpu_has_avx2()) {
    c.set_path(CheckPath::kAvx2);
    EXPECT_EQ(c.path(), CheckPath::kAvx2);
  } else {
    EXPECT_THROW(c.set_path(CheckPath::kAvx2), std::invalid_argument);
  }
}

// the lanes hold every sphere of each body once, in order, and pad its last
// group with copies of its first
TEST(ArmCheckerAvx2, SphereLanesHoldEachBodysSpheres) {
  for (const ArmSpheres* arm : {&arms().pusher, &arms().stacker}) {
    const detail::SphereLanes lanes = detail::make_sphere_lanes(*arm);
    constexpr int L = detail::SphereLanes::kLanes;
    for (int b = 0; b < kNumBodies; ++b) {
      const Body& body = arm->bodies[b];
      const int groups = lanes.first_group[b + 1] - lanes.first_group[b];
      EXPECT_EQ(groups, (body.count + L - 1) / L) << "body " << b;
      for (int k = 0; k < groups * L; ++k) {
        const Ball& want = arm->balls[body.first + (k < body.count ? k : 0)];
        const double* g =
            lanes.data.data() + (lanes.first_group[b] + k / L) * detail::SphereLanes::kGroupDoubles;
        EXPECT_EQ(g[0 * L + k % L], want.c.x());
        EXPECT_EQ(g[1 * L + k % L], want.c.y());
        EXPECT_EQ(g[2 * L + k % L], want.c.z());
        EXPECT_EQ(g[3 * L + k % L], want.r);
      }
    }
  }
}

// many random configurations, every yes/no entry point, in each world
TEST(ArmCheckerAvx2, AgreesOnRandomConfigurations) {
  SKIP_WITHOUT_AVX2();
  std::mt19937_64 rng(11);
  const CollisionWorld worlds[] = {tower_world(), slid_world(rng), cluttered_world(rng)};
  std::uniform_real_distribution<double> grow(0.0, 0.03), delta(0.0, 0.2);
  for (const CollisionWorld& world : worlds) {
    const Pair c = checkers(arms().pusher, pusher_base(), world, 0.005);
    int valid = 0, kinds[5] = {0, 0, 0, 0, 0};
    constexpr int kSamples = 6000;
    for (int n = 0; n < kSamples; ++n) {
      const JointVector q = random_q(rng);
      const bool v = c.scalar->is_valid(q);
      ASSERT_EQ(c.simd->is_valid(q), v) << q.transpose();
      valid += v;
      ++kinds[static_cast<int>(c.scalar->first_collision(q).kind)];
      ArmChecker::Growth g;
      for (double& x : g) x = grow(rng);
      ASSERT_EQ(c.simd->is_free_grown(q, g), c.scalar->is_free_grown(q, g)) << q.transpose();
      JointVector D;
      for (int i = 0; i < kNumJoints; ++i) D[i] = delta(rng);
      ASSERT_EQ(c.simd->is_free_swept(q, D), c.scalar->is_free_swept(q, D)) << q.transpose();
    }
    // both answers, and every kind of collision the world holds
    EXPECT_GT(valid, kSamples / 20);
    EXPECT_LT(valid, kSamples - kSamples / 20);
    EXPECT_GT(kinds[static_cast<int>(CollisionReport::Kind::kBox)], 100);
    EXPECT_GT(kinds[static_cast<int>(CollisionReport::Kind::kSelf)], 10);
    EXPECT_GT(kinds[static_cast<int>(CollisionReport::Kind::kJointLimit)], 10);
    if (!world.arms().empty()) {
      EXPECT_GT(kinds[static_cast<int>(CollisionReport::Kind::kArm)], 10);
    }
  }
}

// at the edge of contact: for a configuration, the inflation at which it
// turns from free to colliding, bisected by the scalar path down to two
// neighbouring doubles; both paths agree at both, where every sphere test
// that decides is a tie to the last bit
TEST(ArmCheckerAvx2, AgreesAtTheContactInflation) {
  SKIP_WITHOUT_AVX2();
  std::mt19937_64 rng(12);
  const CollisionWorld worlds[] = {tower_world(), slid_world(rng), cluttered_world(rng)};
  int edges = 0,
      world_edges = 0;  // world_edges: the contact is with a box or the other arm (the SIMD tests)
  for (const CollisionWorld& world : worlds) {
    for (int n = 0; n < 800; ++n) {
      const JointVector q = random_q(rng);
      double lo = 0.0, hi = 0.1;  // m
      if (!checkers(arms().pusher, pusher_base(), world, lo).scalar->is_valid(q)) continue;
      if (checkers(arms().pusher, pusher_base(), world, hi).scalar->is_valid(q)) continue;
      while (std::nextafter(lo, hi) < hi) {
        const double mid = lo + 0.5 * (hi - lo);
        if (mid <= lo || mid >= hi) break;
        (checkers(arms().pusher, pusher_base(), world, mid).scalar->is_valid(q) ? lo : hi) = mid;
      }
      for (const double infl : {lo, hi}) {
        const Pair c = checkers(arms().pusher, pusher_base(), world, infl);
        ASSERT_EQ(c.simd->is_valid(q), c.scalar->is_valid(q))
            << "inflation " << infl << " at " << q.transpose();
      }
      EXPECT_TRUE(checkers(arms().pusher, pusher_base(), world, lo).simd->is_valid(q));
      const Pair at = checkers(arms().pusher, pusher_base(), world, hi);
      EXPECT_FALSE(at.simd->is_valid(q));
      ++edges;
      const CollisionReport::Kind kind = at.scalar->first_collision(q).kind;
      world_edges += kind == CollisionReport::Kind::kBox || kind == CollisionReport::Kind::kArm;
    }
  }
  EXPECT_GT(edges, 500);
  EXPECT_GT(world_edges, 50);
}

// at the edge of contact in joint space: free and colliding configurations
// bisected along the segment between them until neighbouring samples, both
// arms (the other one in the world)
TEST(ArmCheckerAvx2, AgreesAtTheContactAlongSegments) {
  SKIP_WITHOUT_AVX2();
  std::mt19937_64 rng(13);
  const CollisionWorld world = slid_world(rng);
  const CollisionWorld tower = tower_world();
  const Pair pusher = checkers(arms().pusher, pusher_base(), world, 0.005);
  const Pair stacker = checkers(arms().stacker, stacker_base(), tower, 0.005);
  int edges = 0;
  for (const Pair* c : {&pusher, &stacker}) {
    for (int n = 0; n < 150; ++n) {
      JointVector a = random_q(rng), b = random_q(rng);
      if (!c->scalar->is_valid(a) || c->scalar->is_valid(b)) continue;
      for (int it = 0; it < 60; ++it) {
        const JointVector m = a + 0.5 * (b - a);
        (c->scalar->is_valid(m) ? a : b) = m;
        ASSERT_EQ(c->simd->is_valid(m), c->scalar->is_valid(m)) << m.transpose();
      }
      ASSERT_TRUE(c->simd->is_valid(a));
      ASSERT_FALSE(c->simd->is_valid(b));
      ++edges;
    }
  }
  EXPECT_GT(edges, 50);
}

// the diagnostics stay on the scalar path: the same first pair whichever path
// answers the yes/no
TEST(ArmCheckerAvx2, FirstCollisionStaysScalar) {
  SKIP_WITHOUT_AVX2();
  std::mt19937_64 rng(14);
  const CollisionWorld world = slid_world(rng);
  const Pair c = checkers(arms().pusher, pusher_base(), world, 0.005);
  for (int n = 0; n < 2000; ++n) {
    const JointVector q = random_q(rng);
    const CollisionReport s = c.scalar->first_collision(q), v = c.simd->first_collision(q);
    ASSERT_EQ(v.kind, s.kind);
    ASSERT_EQ(v.body, s.body);
    ASSERT_EQ(v.other, s.other);
    ASSERT_EQ(v.other_body, s.other_body);
    ASSERT_EQ(v.collision(), !c.simd->is_valid(q));
  }
}

// what the planner sees is the same: RRT-Connect with the hierarchical motion
// check (is_free_swept, is_free_grown, is_valid) grows the same trees on every
// game problem, same seed, bit-identical paths and the same check counts
TEST(ArmCheckerAvx2, PlansAreTheSameOnBothPaths) {
  SKIP_WITHOUT_AVX2();
  const bench::GameArms game(arms().model);
  const std::vector<ObstacleBox> boxes = scene_boxes();
  const std::vector<bench::Problem> problems = bench::game_problems(game, boxes, 0.001);
  ASSERT_GE(problems.size(), 20u);
  for (const bench::Problem& p : problems) {
    const CollisionWorld world = bench::problem_world(game, boxes, p);
    const Pair c = checkers(game.spheres(p.arm), bench::GameArms::base(p.arm), world, 0.001);
    const SphereMotionValidator scalar(*c.scalar, 0.002), simd(*c.simd, 0.002);
    for (const bool direct : {true, false}) {
      RrtOptions o;
      o.try_direct = direct;
      std::mt19937_64 rng_a(5), rng_b(5);
      const RrtResult a = rrt_connect(p.start, p.goal, *c.scalar, scalar, o, rng_a);
      const RrtResult b = rrt_connect(p.start, p.goal, *c.simd, simd, o, rng_b);
      ASSERT_EQ(a.status, b.status) << p.name;
      EXPECT_EQ(a.stats.iterations, b.stats.iterations) << p.name;
      EXPECT_EQ(a.stats.checks, b.stats.checks) << p.name;
      ASSERT_EQ(a.path.size(), b.path.size()) << p.name;
      for (size_t i = 0; i < a.path.size(); ++i) EXPECT_EQ(a.path[i], b.path[i]) << p.name;
    }
  }
}

}  // namespace
}  // namespace jenga::planners
