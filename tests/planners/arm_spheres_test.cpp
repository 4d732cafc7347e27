#include "planners/arm_spheres.h"

#include <gtest/gtest.h>

#include <random>

#include "robots/kinematics.h"
#include "robots/model_io.h"

namespace jenga::planners {
namespace {

// rounding in the coverage test: points are placed by a few products
constexpr double kRound = 1e-12;  // m
constexpr int kCapsuleSamples = 4000;

JointVector random_q(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
  return q;
}

// a uniform point in the capsule: a point of the segment plus a point of the ball
Eigen::Vector3d point_in_capsule(const Capsule& c, std::mt19937_64& rng, bool on_surface) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  const double r = on_surface ? c.radius : c.radius * std::cbrt(u(rng));
  return c.a + u(rng) * (c.b - c.a) + r * dir;
}

bool inside_any(const std::vector<Ball>& balls, int first, int count, const Eigen::Vector3d& p) {
  for (int i = first; i < first + count; ++i)
    if ((balls[i].c - p).norm() <= balls[i].r + kRound) return true;
  return false;
}

TEST(CoverCapsule, EveryPointOfTheCapsuleIsInsideASphere) {
  std::mt19937_64 rng(7);
  const Capsule caps[] = {{{0, 0, 0}, {0.2, 0, 0}, 0.03}, {{0, 0, 0}, {0, 0, 0.12}, 0.004},
                          {{0.1, 0.1, 0}, {0.1, 0.1, 0}, 0.01}, {{0, 0, 0}, {0.01, 0.02, 0.03}, 0.05}};
  for (const Capsule& c : caps) {
    const std::vector<Ball> balls = cover_capsule(c);
    for (int k = 0; k < kCapsuleSamples; ++k)
      EXPECT_TRUE(inside_any(balls, 0, static_cast<int>(balls.size()), point_in_capsule(c, rng, k % 2 == 0)));
  }
}

TEST(CoverCapsule, ExcessIsBounded) {
  const Capsule c{{0, 0, 0}, {0.3, 0, 0}, 0.04};
  const SphereOptions o;
  for (const Ball& b : cover_capsule(c, o)) EXPECT_LE(b.r, c.radius + std::max(o.excess_ratio * c.radius, o.min_excess) + kRound);
}

// every capsule of every link and of both tools, sampled in its own frame and
// mapped to the home base frame, lies inside one of its body's spheres
TEST(ArmSpheres, CoverEveryLinkAndToolCapsule) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 rng(11);
  for (const char* tool : {"stick", "suction"}) {
    const ArmSpheres s = build_arm_spheres(model, tool);
    for (int b = 0; b < kNumBodies; ++b) {
      const auto& caps = b < kToolBody ? model.links[b].collision : model.tool(tool).collision;
      const Eigen::Isometry3d M = b < kToolBody ? model.M_link[b] : model.M_flange;
      ASSERT_FALSE(caps.empty());
      for (const Capsule& c : caps)
        for (int k = 0; k < kCapsuleSamples; ++k)
          ASSERT_TRUE(inside_any(s.balls, s.bodies[b].first, s.bodies[b].count, M * point_in_capsule(c, rng, k % 2 == 0)))
              << tool << " body " << b;
      // the body's bound encloses its spheres
      for (int i = 0; i < s.bodies[b].count; ++i) {
        const Ball& x = s.balls[s.bodies[b].first + i];
        EXPECT_LE((x.c - s.bodies[b].bound.c).norm() + x.r, s.bodies[b].bound.r + kRound);
      }
    }
  }
}

TEST(ArmSpheres, AttachedCapsulesJoinTheTool) {
  const ArmModel& model = default_arm_model();
  const ArmSpheres plain = build_arm_spheres(model, "suction");
  const ArmSpheres carrying = build_arm_spheres(model, "suction", {{{-0.03, 0, 0.25}, {0.03, 0, 0.25}, 0.012}});
  EXPECT_GT(carrying.bodies[kToolBody].count, plain.bodies[kToolBody].count);
  EXPECT_GT(carrying.lever[0], plain.lever[0]);
}

TEST(ArmSpheres, BodyFramesMatchFk) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 rng(3);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() << 0.2, -0.1, 0.05;
  X_WB.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int k = 0; k < 100; ++k) {
    const JointVector q = random_q(rng);
    const LinkPoses L = fk_links(model, q);
    const BodyFrames f = body_frames(model, X_WB, q);
    for (int i = 0; i <= kNumJoints; ++i) {
      // frame i times the home link pose is the link pose
      const Eigen::Isometry3d X = X_WB * L.X_BL[i];
      const Eigen::Vector3d x = model.M_link[i].translation();
      EXPECT_LT((f.apply(i, x) - X.translation()).norm(), 1e-12);
    }
    EXPECT_LT((f.apply(kNumJoints, model.M_flange.translation()) - (X_WB * L.X_BF).translation()).norm(), 1e-12);
  }
}

// the lever bound holds: along random straight segments, densely sampled, no
// sphere centre travels farther than travel_bound_at (<= travel_bound)
TEST(ArmSpheres, TravelBoundHoldsAlongSegments) {
  const ArmModel& model = default_arm_model();
  const ArmSpheres s = build_arm_spheres(model, "stick");
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 200; ++k) {
    const JointVector a = random_q(rng);
    JointVector d;
    for (int i = 0; i < kNumJoints; ++i) d[i] = u(rng);
    const double bound = travel_bound_at(s, a, d);
    EXPECT_LE(bound, travel_bound(s, d) + kRound);
    const std::vector<Ball> w0 = world_balls(s, X_WB, a);
    std::vector<Ball> prev = w0;
    std::vector<double> path(s.balls.size(), 0.0);
    constexpr int kDense = 200;
    for (int j = 1; j <= kDense; ++j) {
      const std::vector<Ball> w = world_balls(s, X_WB, a + d * (double(j) / kDense));
      for (size_t i = 0; i < w.size(); ++i) path[i] += (w[i].c - prev[i].c).norm();
      prev = w;
    }
    for (double p : path) EXPECT_LE(p, bound + kRound);
  }
}

// the per-body bound of the swept test holds: along straight paths from q
// that move joint i by up to D_i (the run of a hierarchical motion check),
// densely sampled, no sphere centre of body B travels farther than G_B, and
// the frames with the precomputed axes are the model's, bit for bit
TEST(ArmSpheres, BodyTravelBoundHoldsAlongPathsWithinTheJointBox) {
  const ArmModel& model = default_arm_model();
  const ArmSpheres s = build_arm_spheres(model, "suction");
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0), mag(0.0, 0.4);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() << 0.2, 0.2, 0.0;
  X_WB.linear() = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double worst = 0.0;  // largest travel / bound seen
  for (int k = 0; k < 200; ++k) {
    const JointVector q = random_q(rng);
    JointVector D, d;
    for (int i = 0; i < kNumJoints; ++i) {
      D[i] = mag(rng);
      d[i] = u(rng) * D[i];  // a corner-or-inside point of the box q +- D
    }
    const BodyFrames f = body_frames(s, X_WB, q);
    const BodyFrames g = body_frames(model, X_WB, q);
    for (int i = 0; i <= kNumJoints; ++i) {
      EXPECT_EQ(f.R[i], g.R[i]);
      EXPECT_EQ(f.p[i], g.p[i]);
    }
    const std::array<double, kNumBodies> G = body_travel_bound(s, f, D);
    EXPECT_EQ(G[0], 0.0);
    std::vector<Ball> prev = world_balls(s, X_WB, q);
    std::vector<double> path(s.balls.size(), 0.0);
    constexpr int kDense = 100;
    for (int j = 1; j <= kDense; ++j) {
      const std::vector<Ball> w = world_balls(s, X_WB, q + d * (double(j) / kDense));
      for (size_t i = 0; i < w.size(); ++i) path[i] += (w[i].c - prev[i].c).norm();
      prev = w;
    }
    for (int b = 1; b < kNumBodies; ++b)
      for (int i = s.bodies[b].first; i < s.bodies[b].first + s.bodies[b].count; ++i) {
        EXPECT_LE(path[i], G[b] + kRound) << "body " << b;
        if (G[b] > 0.0) worst = std::max(worst, path[i] / G[b]);
      }
  }
  // conservative, not absurdly so
  EXPECT_GT(worst, 0.3);
}

TEST(ArmSpheres, SelfPairsAreNonAdjacentAndFreeAtHome) {
  const ArmSpheres s = build_arm_spheres(default_arm_model(), "stick");
  EXPECT_FALSE(s.self_pairs.empty());
  for (const auto& [a, b] : s.self_pairs) EXPECT_GE(b - a, 2);
  // the tool can reach the shoulder and the upper arm: those pairs are checked
  auto has = [&](int a, int b) {
    for (const auto& p : s.self_pairs)
      if (p[0] == a && p[1] == b) return true;
    return false;
  };
  EXPECT_TRUE(has(1, kToolBody));
  EXPECT_TRUE(has(2, kToolBody));
  EXPECT_TRUE(has(0, kToolBody));
}

}  // namespace
}  // namespace jenga::planners
