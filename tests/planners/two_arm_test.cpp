#include "planners/two_arm.h"

#include <gtest/gtest.h>

#include "bench/planning_problems.h"
#include "planners/scene_boxes.h"
#include "robots/model_io.h"

namespace jenga::planners {
namespace {

using Arms = bench::GameArms;

// both arms leaning 46 deg toward the tower's axis (joint 1 by -90 deg turns
// the arm toward -x_B) reach 0.1 m past it: they meet above the middle
JointVector toward_centre() {
  JointVector q = JointVector::Zero();
  q[0] = -M_PI / 2;
  q[1] = -0.8;
  return q;
}

// an independent check: do the arms' spheres overlap at time t (no inflation)?
bool overlap_at(const Arms& a, const TimedArm& p, const TimedArm& s, double t) {
  const auto wp = world_balls(a.pusher, p.X_WB, p.trajectory->sample(t - p.start_time).q);
  const auto ws = world_balls(a.stacker, s.X_WB, s.trajectory->sample(t - s.start_time).q);
  for (const Ball& x : wp)
    for (const Ball& y : ws)
      if ((x.c - y.c).norm() < x.r + y.r) return true;
  return false;
}

TEST(TwoArm, MeetingInTheMiddleIsFoundAndADelayAvoidsIt) {
  const Arms a(default_arm_model());
  // the stacker leans back from over the middle, slowly, while the pusher
  // turns from beside it to leaning over the middle
  JointVector away = toward_centre(), beside = JointVector::Zero();
  away[1] = 0.5;
  beside[0] = M_PI / 2;
  const Trajectory leave = time_parameterize({toward_centre(), away}, a.model, {0.1, 0.1});  // slowly
  const Trajectory enter = time_parameterize({beside, toward_centre()}, a.model, {0.5, 0.5});
  TimedArm pusher{&a.pusher, pusher_base(), &enter, 0.0};
  const TimedArm stacker{&a.stacker, stacker_base(), &leave, 0.0};
  const auto c = first_conflict(pusher, stacker);
  ASSERT_TRUE(c);
  EXPECT_GT(c->t, 0.0);
  EXPECT_LE(c->t, enter.duration());
  const auto delay = earliest_safe_delay(pusher, stacker, 0.1, 10.0);
  ASSERT_TRUE(delay);
  EXPECT_GT(*delay, 0.0);
  pusher.start_time = *delay;
  EXPECT_FALSE(first_conflict(pusher, stacker));
  // independently: no overlap at a dense sampling (1 ms) of the delayed motions
  const double end = pusher.start_time + enter.duration() + 0.5;
  for (double t = 0.0; t <= end; t += 0.001) ASSERT_FALSE(overlap_at(a, pusher, stacker, t)) << t;
}

TEST(TwoArm, ApartArmsNeverMeet) {
  const Arms a(default_arm_model());
  JointVector up = JointVector::Zero(), side = JointVector::Zero();
  side[0] = M_PI / 2;  // turned away from the tower
  const Trajectory p = time_parameterize({up, side}, a.model);
  const Trajectory s = time_parameterize({side, up}, a.model);
  EXPECT_FALSE(first_conflict({&a.pusher, pusher_base(), &p, 0.0}, {&a.stacker, stacker_base(), &s, 0.3}));
}

TEST(TwoArm, BothAtRestInTheMiddleNeverClear) {
  const Arms a(default_arm_model());
  const Trajectory still = time_parameterize({toward_centre()}, a.model);
  const Trajectory move = time_parameterize({JointVector::Zero(), toward_centre()}, a.model);
  EXPECT_FALSE(earliest_safe_delay({&a.pusher, pusher_base(), &move, 0.0}, {&a.stacker, stacker_base(), &still, 0.0}, 0.5, 2.0));
}

}  // namespace
}  // namespace jenga::planners
