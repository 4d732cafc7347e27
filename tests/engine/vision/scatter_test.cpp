#include "engine/vision/scatter.h"

#include <gtest/gtest.h>

namespace jenga {
namespace {

// corners of a flat block's footprint
std::vector<Eigen::Vector2d> corners(const BlockInput& b) {
  std::vector<Eigen::Vector2d> c;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const Eigen::Vector3d p = b.X_WB * Eigen::Vector3d(0.5 * sx * b.size.x(), 0.5 * sy * b.size.y(), 0);
      c.push_back(p.head<2>());
    }
  return c;
}

// distance between two convex quads' boundaries when disjoint, by sampling
// their edges finely: an independent check of the SAT used to place them
double footprint_distance(const BlockInput& a, const BlockInput& b) {
  auto edge_points = [](const BlockInput& x) {
    const auto c = corners(x);
    const int order[4] = {0, 1, 3, 2};
    std::vector<Eigen::Vector2d> pts;
    for (int k = 0; k < 4; ++k)
      for (int s = 0; s <= 40; ++s)
        pts.push_back(c[order[k]] + (c[order[(k + 1) % 4]] - c[order[k]]) * (s / 40.0));
    return pts;
  };
  double best = 1e9;
  for (const auto& p : edge_points(a))
    for (const auto& q : edge_points(b)) best = std::min(best, (p - q).norm());
  return best;
}

TEST(Scatter, BlocksLieFlatInsideTheRegionsAndApart) {
  ScatterOptions o;
  o.count = 54;
  o.seed = 7;
  const auto blocks = scatter_blocks(o);
  ASSERT_EQ(blocks.size(), 54u);
  const auto regions = default_scatter_regions();
  for (size_t i = 0; i < blocks.size(); ++i) {
    EXPECT_NEAR(blocks[i].X_WB.translation().z(), 0.0075, 1e-12);
    EXPECT_NEAR(blocks[i].X_WB.linear().col(2).z(), 1.0, 1e-12);  // flat
    bool in_one = false;
    for (const auto& r : regions) {
      bool all = true;
      for (const auto& c : corners(blocks[i])) all = all && r.contains(c);
      in_one = in_one || all;
    }
    EXPECT_TRUE(in_one) << i;
    for (size_t j = 0; j < i; ++j)
      if ((blocks[i].X_WB.translation() - blocks[j].X_WB.translation()).norm() < 0.1) {
        EXPECT_GE(footprint_distance(blocks[i], blocks[j]), o.min_gap - 2e-4) << i << " " << j;  // sampling step
      }
  }
}

TEST(Scatter, SeededAndDeterministic) {
  ScatterOptions o;
  const auto a = scatter_blocks(o), b = scatter_blocks(o);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(a[i].X_WB.isApprox(b[i].X_WB, 0.0));
  o.seed = 2;
  EXPECT_FALSE(scatter_blocks(o)[0].X_WB.isApprox(a[0].X_WB, 1e-6));
}

TEST(Scatter, RegionsClearOfTowerAndArms) {
  for (const auto& r : default_scatter_regions()) {
    // pedestal footprint |x|, |y| < 0.07 and arm bases (r = 0.075) at (+-0.2, +-0.2)
    EXPECT_FALSE(r.intersects(Eigen::AlignedBox2d(Eigen::Vector2d(-0.07, -0.07), Eigen::Vector2d(0.07, 0.07))));
    for (const Eigen::Vector2d& c : {Eigen::Vector2d(-0.2, -0.2), Eigen::Vector2d(0.2, 0.2)})
      EXPECT_GT(r.exteriorDistance(c), 0.075);
  }
}

TEST(Scatter, TooManyBlocksIsAnError) {
  ScatterOptions o;
  o.count = 400;
  o.max_attempts = 20000;
  EXPECT_THROW(scatter_blocks(o), std::runtime_error);
  o.count = -1;
  EXPECT_THROW(scatter_blocks(o), std::invalid_argument);
}

TEST(Scatter, ReachAnnulusAndKeepOutsHold) {
  ScatterOptions o;
  o.count = 40;
  o.seed = 11;
  o.regions = {Eigen::AlignedBox2d(Eigen::Vector2d(-0.57, -0.42), Eigen::Vector2d(0.57, 0.42))};
  o.reach_center = Eigen::Vector2d(0.2, 0.2);
  o.reach_min = 0.12;
  o.reach_max = 0.40;
  const Eigen::AlignedBox2d tower(Eigen::Vector2d(-0.1, -0.1), Eigen::Vector2d(0.1, 0.1));
  o.keep_out = {tower};
  const auto blocks = scatter_blocks(o);
  ASSERT_EQ(blocks.size(), 40u);
  for (const BlockInput& b : blocks) {
    for (const Eigen::Vector2d& c : corners(b)) {
      const double r = (c - o.reach_center).norm();
      EXPECT_GE(r, o.reach_min);
      EXPECT_LE(r, o.reach_max);
    }
    // no point of the footprint inside the keep-out: sample it densely
    const Eigen::Vector3d hx = b.X_WB.linear().col(0) * 0.5 * b.size.x();
    const Eigen::Vector3d hy = b.X_WB.linear().col(1) * 0.5 * b.size.y();
    for (int i = -10; i <= 10; ++i)
      for (int j = -10; j <= 10; ++j) {
        const Eigen::Vector3d p = b.X_WB.translation() + hx * (i / 10.0) + hy * (j / 10.0);
        EXPECT_FALSE(tower.contains(p.head<2>())) << p.transpose();
      }
  }
  o.reach_max = 0.1;  // inside reach_min
  EXPECT_THROW(scatter_blocks(o), std::invalid_argument);
}

}  // namespace
}  // namespace jenga
