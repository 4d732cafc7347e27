#include "robots/geometry.h"

#include <gtest/gtest.h>

#include <random>

namespace jenga {
namespace {

// a point counts as on the box's boundary within this (m): rounding in t * d
constexpr double kSurfaceTol = 1e-12;

bool inside(const Eigen::Vector3d& p, const Eigen::Vector3d& half, double margin) {
  return (p.cwiseAbs() - half).maxCoeff() <= margin;
}

TEST(LineBoxSlabs, StraightThroughEntersTheNearFaceAndLeavesTheFar) {
  const Eigen::Vector3d half(0.5, 0.25, 0.1);
  const auto c = line_box_slabs({-2.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, half);
  ASSERT_TRUE(c);
  EXPECT_DOUBLE_EQ(c->t_enter, 1.5);
  EXPECT_DOUBLE_EQ(c->t_exit, 2.5);
  EXPECT_EQ(c->enter_axis, 0);
  EXPECT_EQ(c->enter_sign, -1.0);
  const auto back = line_box_slabs({0.0, 0.0, 3.0}, {0.0, 0.0, -2.0}, half);
  ASSERT_TRUE(back);
  EXPECT_DOUBLE_EQ(back->t_enter, 1.45);  // in units of the direction's length
  EXPECT_EQ(back->enter_axis, 2);
  EXPECT_EQ(back->enter_sign, 1.0);
}

TEST(LineBoxSlabs, ParallelOutsideASlabMissesInsideCrosses) {
  const Eigen::Vector3d half(0.5, 0.5, 0.5);
  EXPECT_FALSE(line_box_slabs({-2.0, 0.6, 0.0}, {1.0, 0.0, 0.0}, half));
  EXPECT_TRUE(line_box_slabs({-2.0, 0.4, 0.0}, {1.0, 0.0, 0.0}, half));
  // a zero direction: the point itself is inside (no face entered) or not
  const auto still = line_box_slabs({0.1, 0.0, 0.0}, Eigen::Vector3d::Zero(), half);
  ASSERT_TRUE(still);
  EXPECT_EQ(still->enter_axis, -1);
  EXPECT_FALSE(line_box_slabs({0.6, 0.0, 0.0}, Eigen::Vector3d::Zero(), half));
}

TEST(LineBoxSlabs, TheLineIsCrossedOnBothSidesOfItsOrigin) {
  const Eigen::Vector3d half(0.5, 0.5, 0.5);
  const auto from_inside = line_box_slabs(Eigen::Vector3d::Zero(), {0.0, 1.0, 0.0}, half);
  ASSERT_TRUE(from_inside);
  EXPECT_DOUBLE_EQ(from_inside->t_enter, -0.5);
  EXPECT_DOUBLE_EQ(from_inside->t_exit, 0.5);
  const auto behind = line_box_slabs({0.0, 2.0, 0.0}, {0.0, 1.0, 0.0}, half);
  ASSERT_TRUE(behind);  // the callers' rays reject it: t_exit < 0
  EXPECT_LT(behind->t_exit, 0.0);
}

// seeded random lines: a crossing's interval lies inside the box and starts on
// the face it names; a miss has no point inside along the line
TEST(LineBoxSlabs, AgreesWithPointsSampledAlongRandomLines) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), size(0.05, 0.5);
  int crossings = 0, misses = 0;
  for (int n = 0; n < 2000; ++n) {
    const Eigen::Vector3d half(size(rng), size(rng), size(rng));
    const Eigen::Vector3d o(u(rng), u(rng), u(rng)), d(u(rng), u(rng), u(rng));
    const auto c = line_box_slabs(o, d, half);
    if (c) {
      ++crossings;
      ASSERT_LE(c->t_enter, c->t_exit);
      ASSERT_GE(c->enter_axis, 0);
      for (double s : {0.0, 0.25, 0.5, 0.75, 1.0})
        EXPECT_TRUE(inside(o + (c->t_enter + s * (c->t_exit - c->t_enter)) * d, half, kSurfaceTol));
      const Eigen::Vector3d p_enter = o + c->t_enter * d;
      EXPECT_NEAR(p_enter[c->enter_axis], c->enter_sign * half[c->enter_axis], kSurfaceTol);
      EXPECT_LT(c->enter_sign * d[c->enter_axis], 0.0);  // moving inward through that face
    } else {
      ++misses;
      for (int i = -400; i <= 400; ++i)
        EXPECT_FALSE(inside(o + (i / 100.0) * d, half, -kSurfaceTol)) << "n = " << n;
    }
  }
  EXPECT_GT(crossings, 100);
  EXPECT_GT(misses, 100);
}

}  // namespace
}  // namespace jenga
