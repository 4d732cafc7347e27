// Arm motion outside a turn (issue 9, lab mode): an arm follows a timed
// trajectory through its joint servos, like every other motion of the game.
// The waypoints are joint configurations; the planners' time
// parameterization (trajectory.h) turns them into one trajectory that stops
// at each waypoint, so the arm stays on the straight segments that were
// checked. The motion is a value the Game steps; nothing here touches a body.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/physics/world.h"
#include "planners/trajectory.h"

namespace jenga::game {

// the first waypoint must be the arm's measured configuration within this
// (rad, every joint): a plan made from a snapshot is refused once the arm has
// moved on; a servo at rest sits well inside it (its error is ~1e-4 rad)
constexpr double kMoveStartTolerance = 0.01;
// at most this many waypoints in one move (a bound on a recorded command)
constexpr size_t kMaxMoveWaypoints = 1000;
// after the trajectory's end the arm is given this long to come to rest
constexpr double kMoveSettle = 0.15;  // s

// what is wrong with a move of an arm at `q_now` along `waypoints`, in words
// (empty list, non-finite values, a joint out of limits naming the waypoint
// and joint, a first waypoint away from q_now); nullopt when it may go
std::optional<std::string> check_move(const ArmModel& model, const JointVector& q_now,
                                      const std::vector<JointVector>& waypoints);

class ArmMotion {
 public:
  // the trajectory through `waypoints` (checked already), starting at `t0`
  ArmMotion(const ArmModel& model, ArmId arm, const std::vector<JointVector>& waypoints,
            const planners::TimingOptions& timing, double t0);

  // the servo reference for the coming step
  void before_step(World& world) const;
  // the trajectory has ended and the arm has had kMoveSettle to settle
  bool done(const World& world) const;

  ArmId arm() const { return arm_; }
  const planners::Trajectory& trajectory() const { return trajectory_; }
  const std::vector<JointVector>& waypoints() const { return waypoints_; }
  double t0() const { return t0_; }

 private:
  ArmId arm_;
  std::vector<JointVector> waypoints_;
  planners::Trajectory trajectory_;
  double t0_ = 0.0;
};

}  // namespace jenga::game
