#include "planners/shortcut.h"

#include <gtest/gtest.h>

#include <random>

namespace jenga::planners {
namespace {

// valid unless joint 0 and joint 1 are both in (-0.5, 0.5): a square pillar
class Pillar final : public ValidityChecker {
 public:
  bool is_valid(const JointVector& q) const override {
    count_check();
    return !(std::abs(q[0]) < 0.5 && std::abs(q[1]) < 0.5);
  }
};
class StepMotion final : public MotionValidator {
 public:
  explicit StepMotion(const ValidityChecker& c) : c_(c) {}
  bool check_motion(const JointVector& a, const JointVector& b) const override {
    count_motion();
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.005)));
    for (int k = 1; k <= n; ++k)
      if (!c_.is_valid(a + (b - a) * (double(k) / n))) return false;
    return true;
  }

 private:
  const ValidityChecker& c_;
};

std::vector<JointVector> detour() {
  // around the pillar with a wiggly path of many waypoints
  std::vector<JointVector> p;
  for (int k = 0; k <= 40; ++k) {
    const double t = M_PI * k / 40;
    JointVector q = JointVector::Zero();
    q[0] = -1.0 * std::cos(t);
    q[1] = -1.0 * std::sin(t) - 0.1 * (k % 2);
    p.push_back(q);
  }
  return p;
}

TEST(Shortcut, ShorterStillValidSameEnds) {
  Pillar c;
  StepMotion m(c);
  std::mt19937_64 rng(5);
  const std::vector<JointVector> p = detour();
  const std::vector<JointVector> s = shortcut_path(p, m, {}, rng);
  EXPECT_LT(path_length(s), path_length(p));
  EXPECT_LT(s.size(), p.size());
  EXPECT_EQ(s.front(), p.front());
  EXPECT_EQ(s.back(), p.back());
  for (size_t i = 1; i < s.size(); ++i) EXPECT_TRUE(m.check_motion(s[i - 1], s[i]));
  // the pillar is in the way: it cannot become a single segment
  EXPECT_GT(s.size(), 2u);
}

TEST(Shortcut, SameSeedSameResult) {
  Pillar c;
  StepMotion m(c);
  std::mt19937_64 r1(9), r2(9);
  const auto a = shortcut_path(detour(), m, {}, r1);
  const auto b = shortcut_path(detour(), m, {}, r2);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
}

TEST(Shortcut, TrivialPaths) {
  AllValidMotion m;
  std::mt19937_64 rng(1);
  EXPECT_TRUE(shortcut_path({}, m, {}, rng).empty());
  const std::vector<JointVector> two = {JointVector::Zero(), JointVector::Ones()};
  EXPECT_EQ(shortcut_path(two, m, {}, rng).size(), 2u);
  EXPECT_DOUBLE_EQ(path_length(two), std::sqrt(6.0));
}

}  // namespace
// the time to run a path when the arm stops at every waypoint
double path_time(const std::vector<JointVector>& p, const JointVector& v, const JointVector& a) {
  double t = 0.0;
  for (size_t i = 1; i < p.size(); ++i) t += segment_time(p[i - 1], p[i], v, a);
  return t;
}

TEST(Shortcut, SegmentTimeIsTheRestToRestProfile) {
  const JointVector v = JointVector::Constant(2.0), a = JointVector::Constant(4.0);
  JointVector b = JointVector::Zero();
  b[2] = 0.5;  // triangular: sqrt(0.5 / 4) up, as long down
  EXPECT_NEAR(segment_time(JointVector::Zero(), b, v, a), 2.0 * std::sqrt(0.5 / 4.0), 1e-12);
  b[2] = 3.0;  // trapezoidal: 0.5 s ramps, 1 m of ramps, 2 m at 2 rad/s
  EXPECT_NEAR(segment_time(JointVector::Zero(), b, v, a), 0.5 + 1.0 + 0.5, 1e-12);
  b[4] = -3.0;  // another joint as far: the same time (all joints move together)
  EXPECT_NEAR(segment_time(JointVector::Zero(), b, v, a), 2.0, 1e-12);
  EXPECT_EQ(segment_time(b, b, v, a), 0.0);
}

TEST(Shortcut, WithLimitsThePathGetsQuickerToRun) {
  Pillar c;
  StepMotion m(c);
  ShortcutOptions o;
  o.max_velocity = JointVector::Constant(2.0);
  o.max_acceleration = JointVector::Constant(3.0);
  const std::vector<JointVector> p = detour();
  for (uint64_t seed : {1u, 2u, 3u, 4u}) {
    std::mt19937_64 rng(seed);
    const std::vector<JointVector> s = shortcut_path(p, m, o, rng);
    EXPECT_LT(path_time(s, o.max_velocity, o.max_acceleration), path_time(p, o.max_velocity, o.max_acceleration));
    EXPECT_EQ(s.front(), p.front());
    EXPECT_EQ(s.back(), p.back());
    for (size_t i = 1; i < s.size(); ++i) EXPECT_TRUE(m.check_motion(s[i - 1], s[i]));
    // no waypoint is left that the straight segment past it could skip
    for (size_t i = 2; i < s.size(); ++i) EXPECT_FALSE(m.check_motion(s[i - 2], s[i])) << "waypoint " << i - 1;
  }
}

}  // namespace jenga::planners
