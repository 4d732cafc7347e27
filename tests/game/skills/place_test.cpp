#include "game/skills/place.h"

#include <gtest/gtest.h>

#include <numbers>

namespace jenga::game {
namespace {

// pure geometry is exact to rounding
constexpr double kExact = 1e-12;

Eigen::Isometry3d pose(double yaw, const Eigen::Vector3d& p, double tilt = 0.0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = p;
  return X;
}

TEST(Place, TheReleasePoseIsTheDropAboveTheSlot) {
  const Eigen::Isometry3d X_WS = pose(0.5, Eigen::Vector3d(0.01, 0.02, 0.2));
  const Eigen::Isometry3d X_WR = release_pose(X_WS, 0.002);
  EXPECT_TRUE(X_WR.linear().isApprox(X_WS.linear(), kExact));
  EXPECT_NEAR((X_WR.translation() - X_WS.translation() - Eigen::Vector3d(0, 0, 0.002)).norm(), 0.0, kExact);
}

TEST(Place, EitherCarryGoalLowersTheBlockIntoTheSlotOneWayRoundOrTheOther) {
  const Eigen::Isometry3d X_WR = pose(0.5 * std::numbers::pi, Eigen::Vector3d(0, 0, 0.15));
  // a block hanging from the L-shaped tool, off its axis and turned
  const Eigen::Isometry3d X_TB = pose(0.4, Eigen::Vector3d(0.012, -0.004, 0.0105), std::numbers::pi);
  const double hover = 0.03;
  for (double tool_yaw : {0.0, 1.0, 2.0, 3.0, -2.0}) {
    const Eigen::Isometry3d X_WT = pose(tool_yaw, Eigen::Vector3d(0.1, 0.1, 0.3), std::numbers::pi);
    const std::vector<Eigen::Isometry3d> goals = carry_goals(X_WR, X_TB, X_WT, hover);
    ASSERT_EQ(goals.size(), 2u);
    bool straight = false, flipped = false;
    for (const Eigen::Isometry3d& g : goals) {
      // straight down `hover` from the goal, the block lies in the release pose, or turned end for end
      const Eigen::Isometry3d X_WB = Eigen::Translation3d(0, 0, -hover) * g * X_TB;
      EXPECT_NEAR((X_WB.translation() - X_WR.translation()).norm(), 0.0, kExact);
      const Eigen::Matrix3d R = X_WR.linear().transpose() * X_WB.linear();
      straight = straight || R.isApprox(Eigen::Matrix3d::Identity(), kExact);
      flipped = flipped ||
                R.isApprox(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix(), kExact);
    }
    EXPECT_TRUE(straight && flipped);
    // the one the tool turns least to first
    EXPECT_LE(pose_turn(X_WT, goals[0]), pose_turn(X_WT, goals[1]) + kExact);
  }
}

TEST(Place, TheFollowUpGoesDownIntoTheSlotAndBackUp) {
  const std::vector<Eigen::Vector3d> lines = carry_follow_up(0.03);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NEAR((lines[0] - Eigen::Vector3d(0, 0, -0.03)).norm(), 0.0, kExact);
  EXPECT_NEAR((lines[0] + lines[1]).norm(), 0.0, kExact);
}

}  // namespace
}  // namespace jenga::game
