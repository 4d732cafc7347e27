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
// the k-d tree answers exactly what the linear scan answers on a large tree;
// how much faster it is belongs to bench/planning_bench, not to a timed test
// (a wall-clock assertion failed under CI's load)
TEST(NearestNeighbors, TreeAgreesWithTheLinearScanOnALargeTree) {
  std::mt19937_64 rng(2);
  NearestNeighbors nn;
  for (int i = 0; i < 20000; ++i) nn.add(random_q(rng));
  for (int k = 0; k < 500; ++k) {
    const JointVector q = random_q(rng);
    EXPECT_EQ(nn.nearest(q), nn.nearest_linear(q));
  }
}

}  // namespace
}  // namespace jenga::planners
