#include "game/arm_motion.h"

#include <cmath>

namespace jenga::game {

std::optional<std::string> check_move(const ArmModel& model, const JointVector& q_now,
                                      const std::vector<JointVector>& waypoints) {
  if (waypoints.empty()) return "waypoints: at least one configuration is needed";
  if (waypoints.size() > kMaxMoveWaypoints)
    return "waypoints: at most " + std::to_string(kMaxMoveWaypoints) + " configurations";
  for (size_t k = 0; k < waypoints.size(); ++k) {
    for (int i = 0; i < kNumJoints; ++i) {
      const double v = waypoints[k][i];
      const std::string where = "waypoints[" + std::to_string(k) + "][" + std::to_string(i) + "]";
      if (!std::isfinite(v)) return where + ": not a finite number";
      const JointLimits& lim = model.limits[i];
      if (v < lim.lower || v > lim.upper)
        return where + ": " + std::to_string(v) + " rad is outside joint " + std::to_string(i + 1) +
               "'s limits [" + std::to_string(lim.lower) + ", " + std::to_string(lim.upper) + "]";
    }
  }
  const double off = (waypoints.front() - q_now).cwiseAbs().maxCoeff();
  if (off > kMoveStartTolerance)
    return "waypoints[0] is " + std::to_string(off) +
           " rad from the arm's configuration (at most " + std::to_string(kMoveStartTolerance) +
           "): the arm has moved since the motion was made";
  return std::nullopt;
}

ArmMotion::ArmMotion(const ArmModel& model, ArmId arm, const std::vector<JointVector>& waypoints,
                     const planners::TimingOptions& timing, double t0)
    : arm_(arm), waypoints_(waypoints), t0_(t0) {
  if (waypoints_.size() == 1) {
    // a single configuration: hold it (a trajectory of one knot)
    trajectory_ = planners::Trajectory(
        {planners::TrajectoryKnot{0.0, waypoints_.front(), JointVector::Zero()}});
  } else {
    trajectory_ = planners::time_parameterize(waypoints_, model, timing);
    if (trajectory_.empty())
      trajectory_ = planners::Trajectory(
          {planners::TrajectoryKnot{0.0, waypoints_.back(), JointVector::Zero()}});
  }
}

void ArmMotion::before_step(World& world) const {
  // the reference at the end of the coming step and its rate (world.h)
  const planners::TrajectorySample s = trajectory_.sample(world.time() + world.dt() - t0_);
  world.command_arm(arm_, s.q, s.qd);
}

bool ArmMotion::done(const World& world) const {
  return world.time() - t0_ >= trajectory_.duration() + kMoveSettle;
}

}  // namespace jenga::game
