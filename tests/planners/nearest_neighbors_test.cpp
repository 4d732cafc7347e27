#include "planners/nearest_neighbors.h"

#include <gtest/gtest.h>

#include <chrono>
#include <random>

namespace jenga::planners {
namespace {

JointVector random_q(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
  return q;
}

TEST(NearestNeighbors, KdTreeMatchesLinear) {
  std::mt19937_64 rng(1);
  NearestNeighbors nn;
  for (int n = 0; n < 3000; ++n) {
    nn.add(random_q(rng));
    if (n % 97 == 0 || n > 2900) {
      const JointVector q = random_q(rng);
      const int a = nn.nearest(q), b = nn.nearest_linear(q);
      // equal distance is enough (ties are measure-zero here anyway)
      EXPECT_EQ((nn.point(a) - q).squaredNorm(), (nn.point(b) - q).squaredNorm());
    }
  }
  EXPECT_EQ(nn.size(), 3000u);
}

TEST(NearestNeighbors, DuplicatesAndClear) {
  NearestNeighbors nn;
  const JointVector q = JointVector::Constant(0.5);
  for (int i = 0; i < 100; ++i) nn.add(q);
  nn.add(JointVector::Zero());
  EXPECT_EQ(nn.nearest(JointVector::Constant(-0.1)), 100);
  nn.clear();
  EXPECT_EQ(nn.size(), 0u);
}

// the k-d tree stays fast as the tree grows: at 20000 points a query costs a
// small fraction of the linear scan (a loose bound; the ratio is ~20x here)
TEST(NearestNeighbors, StaysFastAsTheTreeGrows) {
  std::mt19937_64 rng(2);
  NearestNeighbors nn;
  for (int i = 0; i < 20000; ++i) nn.add(random_q(rng));
  std::vector<JointVector> qs(500);
  for (JointVector& q : qs) q = random_q(rng);
  int sink = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (const JointVector& q : qs) sink += nn.nearest(q);
  const double kd = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t0 = std::chrono::steady_clock::now();
  for (const JointVector& q : qs) sink -= nn.nearest_linear(q);
  const double lin = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(sink, 0);
  RecordProperty("kd_over_linear", std::to_string(kd / lin));
  EXPECT_LT(kd, 0.5 * lin);
}

}  // namespace
}  // namespace jenga::planners
