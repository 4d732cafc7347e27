// The stacker's take of a pushed-out block (issue 6, step 3 of a turn): where
// the cup grips the protruding end, from which hover poses it comes down (the
// cup's rolls ranked by whether the next slot can then be reached), and the
// straight lines after it (down onto the top face, the pull along the push
// axis until the block is clear of the footprint, the lift). Pure geometry
// and IK: the turn plans and runs the moves.
#pragma once

#include <vector>

#include "engine/physics/world.h"
#include "game/tower_rules.h"
#include "game/turn_def.h"

namespace jenga::game {

struct TakePlan {
  Eigen::Isometry3d grip_X_WT = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> goals;  // hover poses over the end, one per cup roll
  // per goal: 0 when the next slot is reachable with that roll (with the
  // margin of TurnDef::place_check_margin), 1 only with the grip exactly as
  // planned, 2 not at all; the goals go by tier
  std::vector<int> tiers;
  std::vector<Eigen::Isometry3d> held_X_TB;  // per goal: the block in the tool frame once gripped with it
  std::vector<Eigen::Vector3d> lines;    // the descent, the pull and the lift, in the world
  double cup_out = 0.0;  // m the cup's lip clears the footprint (< 0: the block is not out enough)
  double end_out = 0.0;  // m the block's end sticks out
};

// how far a block at X_WB (its long side `length`) must be pulled along the
// unit `push_dir_W` until its trailing end clears the footprint by def.pull_clearance
double pull_length(const World& world, const TurnDef& def, const Eigen::Vector3d& push_dir_W,
                   const Eigen::Isometry3d& X_WB, double length);

// how the stacker takes a block lying at X_WB (pushed out along push_dir_W)
// and places it in rules.next_placement()
TakePlan plan_take(const World& world, const TowerRules& rules, const TurnDef& def, const Eigen::Vector3d& push_dir_W,
                   const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& size);

// the hover poses the stacker comes to: the cup rolls of the best tier there
// is (a block taken with a roll of a worse tier may not be placed)
std::vector<Eigen::Isometry3d> approach_goals(const TakePlan& take);

}  // namespace jenga::game
