#include "game/skills/skill_planner.h"

#include <gtest/gtest.h>

#include <numbers>

#include "robots/model_io.h"

namespace jenga::game {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

TEST(LimitRoom, AGoalRightAtAJointLimitIsTakenTwoPiRound) {
  const ArmModel model = default_arm_model();
  ASSERT_NEAR(model.limits[5].upper, kTwoPi, 1e-6);
  // a carry goal that unwrapped to wrist 3 at 2 pi less 0.2 mrad (seen in a
  // 54-block build: the rise after the release then ran into the limit)
  JointVector q;
  q << 0.56, -0.70, 1.97, 1.87, 0.56, model.limits[5].upper - 0.0002;
  const JointVector r = off_limits(model, q);
  EXPECT_NEAR(r[5], q[5] - kTwoPi, 1e-12);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(r[i], q[i]) << "joint " << i + 1;
  // the same at the lower limit
  q[5] = model.limits[5].lower + 0.01;
  EXPECT_NEAR(off_limits(model, q)[5], q[5] + kTwoPi, 1e-12);
  // a joint with room is left as it is
  q[5] = model.limits[5].upper - 2.0 * kLimitRoom;
  EXPECT_EQ(off_limits(model, q)[5], q[5]);
}

TEST(LimitRoom, AJointWhoseLimitsSpanLessThanTwoPiHasNowhereToGo) {
  ArmModel model = default_arm_model();
  model.limits[2].lower = -3.0;
  model.limits[2].upper = 3.0;
  JointVector q = JointVector::Zero();
  q[2] = 2.99;
  EXPECT_EQ(off_limits(model, q)[2], 2.99);
}

TEST(LimitRoom, AnArmJustPastALimitStartsFromTheLimitAndOneFarPastDoesNot) {
  const ArmModel model = default_arm_model();
  JointVector q = JointVector::Zero();
  q[5] = model.limits[5].upper + 0.00016;  // a servo's overshoot, as seen
  q[0] = model.limits[0].lower - 0.0001;
  const JointVector r = back_to_limits(model, q);
  EXPECT_EQ(r[5], model.limits[5].upper);
  EXPECT_EQ(r[0], model.limits[0].lower);
  // further past than an overshoot: a real violation, left for the checks to refuse
  q[5] = model.limits[5].upper + 2.0 * kLimitOvershoot;
  EXPECT_EQ(back_to_limits(model, q)[5], q[5]);
}

}  // namespace
}  // namespace jenga::game
