#include "planners/trajectory.h"

#include <gtest/gtest.h>

#include <random>

#include "robots/model_io.h"

namespace jenga::planners {
namespace {

// the Hermite pieces reproduce the quadratic profile up to rounding; limits
// hold to this relative slack
constexpr double kLimitSlack = 1e-9;
// continuity across a knot, evaluated just before and after it (dt = 1e-9 s):
// velocity changes by at most a_max dt ~ 1e-8
constexpr double kContinuity = 1e-6;

std::vector<JointVector> random_path(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<JointVector> p;
  for (int k = 0; k < n; ++k) {
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
    p.push_back(q);
  }
  return p;
}

TEST(Trajectory, EndpointsAndWaypointsExact) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 rng(1);
  const auto path = random_path(rng, 5);
  const Trajectory t = time_parameterize(path, model);
  EXPECT_EQ(t.sample(0.0).q, path.front());
  EXPECT_EQ(t.sample(t.duration()).q, path.back());
  EXPECT_EQ(t.sample(t.duration() + 1.0).q, path.back());
  EXPECT_EQ(t.sample(-1.0).q, path.front());
  EXPECT_EQ(t.sample(t.duration()).qd, JointVector::Zero());
  // every waypoint is a knot, reached exactly, at rest
  int found = 0;
  for (const TrajectoryKnot& k : t.knots())
    for (const JointVector& w : path)
      if (k.q == w) {
        ++found;
        EXPECT_EQ(k.qd, JointVector::Zero());
      }
  EXPECT_EQ(found, 5);
}

TEST(Trajectory, WithinVelocityAndAccelerationLimits) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 rng(2);
  for (double scale : {1.0, 0.3}) {
    TimingOptions o;
    o.velocity_scale = scale;
    o.acceleration_scale = scale;
    const Trajectory t = time_parameterize(random_path(rng, 6), model, o);
    EXPECT_LE(t.limit_ratio(model), scale * (1 + kLimitSlack));
    // and by dense sampling, independent of limit_ratio
    for (int k = 0; k <= 5000; ++k) {
      const TrajectorySample s = t.sample(t.duration() * k / 5000);
      for (int i = 0; i < kNumJoints; ++i) {
        EXPECT_LE(std::abs(s.qd[i]), scale * model.limits[i].velocity * (1 + kLimitSlack));
        EXPECT_LE(std::abs(s.qdd[i]), scale * model.limits[i].acceleration * (1 + kLimitSlack));
      }
    }
  }
}

TEST(Trajectory, ContinuousInPositionAndVelocity) {
  const ArmModel& model = default_arm_model();
  std::mt19937_64 rng(3);
  const Trajectory t = time_parameterize(random_path(rng, 4), model);
  for (size_t k = 1; k + 1 < t.knots().size(); ++k) {
    const double tk = t.knots()[k].t;
    const TrajectorySample a = t.sample(tk - 1e-9), b = t.sample(tk + 1e-9);
    EXPECT_LT((a.q - b.q).norm(), kContinuity);
    EXPECT_LT((a.qd - b.qd).norm(), kContinuity);
  }
}

// all joints start and stop together and stay on the straight segment: at any
// time q - a is parallel to b - a (the seed's V-REP problem, IV.C.1)
TEST(Trajectory, JointsMoveTogetherOnTheSegment) {
  const ArmModel& model = default_arm_model();
  JointVector a = JointVector::Zero(), b;
  b << 0.1, -2.0, 0.5, 3.0, -0.2, 1.0;  // very different joint deltas
  const Trajectory t = time_parameterize({a, b}, model);
  const JointVector d = (b - a).normalized();
  for (int k = 0; k <= 1000; ++k) {
    const JointVector q = t.sample(t.duration() * k / 1000).q - a;
    EXPECT_LT((q - q.dot(d) * d).norm(), 1e-12);
  }
  // some joint reaches its limit: the profile is time-optimal for the segment
  EXPECT_GT(t.limit_ratio(model), 1.0 - 1e-9);
}

TEST(Trajectory, RepeatedWaypointsAndSinglePoint) {
  const ArmModel& model = default_arm_model();
  const JointVector a = JointVector::Constant(0.3);
  const Trajectory one = time_parameterize({a}, model);
  EXPECT_EQ(one.duration(), 0.0);
  EXPECT_EQ(one.sample(1.0).q, a);
  const Trajectory rep = time_parameterize({a, a, JointVector::Zero()}, model);
  EXPECT_EQ(rep.sample(rep.duration()).q, JointVector::Zero());
  EXPECT_THROW(Trajectory({{0.0, a, a}, {0.0, a, a}}), std::invalid_argument);
}

TEST(Trajectory, DenseParameterizationKeepsLimits) {
  const ArmModel& model = default_arm_model();
  // a curved dense path: a quarter circle in joints 1 and 2, 200 samples
  std::vector<JointVector> p;
  std::vector<double> u;
  for (int k = 0; k <= 200; ++k) {
    const double s = M_PI / 2 * k / 200;
    JointVector q = JointVector::Zero();
    q[0] = std::cos(s);
    q[1] = std::sin(s);
    p.push_back(q);
    u.push_back(0.1 * s);  // metres of a notional tool path
  }
  const Trajectory t = time_parameterize_dense(p, u, 0.5, 2.0, model);
  EXPECT_EQ(t.sample(0).q, p.front());
  EXPECT_EQ(t.sample(t.duration()).q, p.back());
  EXPECT_LE(t.limit_ratio(model), 1.0 + kLimitSlack);
  for (size_t k = 1; k + 1 < t.knots().size(); ++k) {
    const double tk = t.knots()[k].t;
    EXPECT_LT((t.sample(tk - 1e-9).qd - t.sample(tk + 1e-9).qd).norm(), kContinuity);
  }
}

}  // namespace
}  // namespace jenga::planners
