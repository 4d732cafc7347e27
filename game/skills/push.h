// The pusher's skill in a turn (issue 6, steps 1-2): a free move to the
// pre-push pose on the block's long axis, then the push along that axis while
// the stick force is watched. The push starts with a probe, slowly through
// the window in which "tight" is judged; a block that resists there is tight
// and the pusher backs off; one that gives is pushed on, faster, to the push
// depth; then the stick backs out along the axis. If the stacker cannot take
// the block with the pusher where it backed out to, the pusher clears the
// way home.
//
// The goals are pure geometry (push_line, pre_push_pose, ...), testable
// without a World; PushSkill plans and watches them.
#pragma once

#include <optional>
#include <set>
#include <vector>

#include "engine/physics/world.h"
#include "game/skills/skill_planner.h"
#include "game/skills/tower_watch.h"
#include "game/turn_def.h"

namespace jenga::game {

// the straight line of a push: along the block's long axis, away from the
// pusher (toward the stacker)
struct PushLine {
  Eigen::Vector3d dir_W = Eigen::Vector3d::Zero();      // unit, horizontal
  Eigen::Vector3d contact_W = Eigen::Vector3d::Zero();  // the centre of the end face the stick meets
  Eigen::Vector3d block_W = Eigen::Vector3d::Zero();    // the block's centre before the push
  // m the stick pushes past the contact: TurnDef::push_depth, plus however
  // far the block lies recessed in the tower (pushed in by an earlier probe),
  // so that it always ends sticking out as far (push_depth_for)
  double depth = 0.0;
};
// how far to push a block whose far end lies `far_out` beyond the tower's
// footprint along the push (< 0: recessed): the push depth, plus the recess
// (at most kMaxRecess: a block pushed in further is not where the rules think)
double push_depth_for(const TurnDef& def, double far_out);
// the push of block `b` of the world's tower, between the world's arms, its depth included
PushLine tower_push_line(const World& world, const TurnDef& def, const BlockState& b);

// the push of a block at X_WB (`size` along its axes), the pusher's base at
// p_W_pusher and the stacker's at p_W_stacker
PushLine push_line(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& size, const Eigen::Vector3d& p_W_pusher,
                   const Eigen::Vector3d& p_W_stacker);
// where the stick waits before the push: on the axis, `clearance` before the
// end face, the stick along the axis (one roll of it: the stick is round)
Eigen::Isometry3d pre_push_pose(const PushLine& line, double clearance);
// the straight moves after the approach, in the world: in to the push depth and back out
std::vector<Eigen::Vector3d> push_follow_up(const PushLine& line, double clearance, double depth);
// the tool at X_WT (its orientation kept) moved onto the axis, `depth` past the contact
Eigen::Isometry3d push_to(Eigen::Isometry3d X_WT, const PushLine& line, double depth);
// the tool at X_WT moved back onto the axis, `clearance` before the contact
Eigen::Isometry3d push_back_off(Eigen::Isometry3d X_WT, const PushLine& line, double clearance);
// N a block of `level` may resist early in the push before it counts as
// tight: deeper blocks carry more of the tower (TurnDef::tight_force)
double tight_threshold(const TurnDef& def, int top_level, int level);
// the stick force low-passed over `tau` by one step of `dt` (the first touch
// is an impact spike that says nothing about how tight a block is)
double low_pass(double filtered, double raw, double dt, double tau);

// what the push has found so far
enum class PushVerdict {
  kUnderWay,  // the stick is pushing; nothing judged yet
  kGave,      // the probe went through the window: the block slides
  kDone,      // the push depth is reached
  kTight,     // the block resisted early (or the force passed the abort force)
  kRisky,     // another block moved or tilted too much (TowerWatch): the push stops
};

class PushSkill {
 public:
  // `skip`: the block and the levels next to it (the stick slides between them)
  PushSkill(World& world, SkillPlanner& planner, const TurnDef& def, uint32_t block, const PushLine& line,
            std::set<uint32_t> skip, double tight_threshold);

  // the free move to the pre-push pose (it carries the push and its retreat)
  std::optional<SkillError> approach();
  // the probe through the tight window, slowly
  std::optional<SkillError> probe();
  // the rest of the push, faster
  std::optional<SkillError> push_out();
  // back out along the axis
  std::optional<SkillError> back_off();
  // home, out of the stacker's way (once a turn)
  std::optional<SkillError> clear();

  // reads the step's stick force and the block's travel while pushing
  // (`probing`: the probe, else the rest): what the push found
  PushVerdict watch(bool probing);

  const PushLine& line() const { return line_; }
  const std::set<uint32_t>& skip() const { return skip_; }
  bool tight() const { return tight_; }
  // the push stopped because the tower moved: which block, how far
  bool risky() const { return risky_.has_value(); }
  const std::optional<Disturbance>& risk() const { return risky_; }
  bool cleared() const { return cleared_; }
  double peak_force() const { return peak_force_; }  // N, filtered
  double distance() const { return distance_; }      // m the block moved along the axis

 private:
  World& world_;
  SkillPlanner& planner_;
  const TurnDef& def_;
  uint32_t block_;
  PushLine line_;
  std::set<uint32_t> skip_;
  double tight_threshold_;
  double filtered_force_ = 0.0;  // N
  double peak_force_ = 0.0;
  double distance_ = 0.0;
  bool tight_ = false;    // the block resisted: the turn ends tight once the stick is out
  TowerWatch watch_;      // every other block, from the start of the push
  std::optional<Disturbance> risky_;  // the tower moved: the turn ends risky once the stick is out
  bool cleared_ = false;  // the pusher went home to make room for the stacker
};

}  // namespace jenga::game
