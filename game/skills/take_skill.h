// The stacker's take of a pushed-out block in a turn (issue 6, step 3): a
// free move over the protruding end (it carries the descent, the pull and
// the lift), down onto the top face, suction on, the pull along the push
// axis until the block is clear of the tower's footprint, and the lift. The
// goals come from game/skills/take.h (pure geometry); this skill plans and
// watches them.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>

#include "engine/physics/world.h"
#include "game/skills/skill_planner.h"
#include "game/skills/take.h"
#include "game/skills/tower_watch.h"
#include "game/tower_rules.h"
#include "game/turn_def.h"

namespace jenga::game {

// can the stacker take `block` (lying as `b`) once it is pushed `depth` out
// along `push_dir_W`, its end anywhere within the slide after the stick
// stops (grip, pull, lift, and then place it in the next slot of
// `rules_after`, the books with the block taken)? Plans nothing, moves
// nothing; the other arm is left out (it will have moved by then)
bool can_take_pushed(const SkillPlanner& planner, const World& world, const TowerRules& rules_after,
                     const TurnDef& def, uint32_t block, const BlockState& b, const Eigen::Vector3d& push_dir_W,
                     double depth, const std::set<uint32_t>& line_skip);
// from the cup roll of take.goals[goal], the carry's hover over the release
// pose X_WR (carry_release_pose of the next slot; either way round) and its
// straight lines into the slot, clear of the tower as it stands, as the carry
// will check them (TurnDef::take_checks_carry)
bool can_carry_from(const SkillPlanner& planner, const TurnDef& def, uint32_t block, const Eigen::Isometry3d& X_WR,
                    const TakePlan& take, size_t goal);
// the hover poses the stacker's approach goes to: approach_goals, and of
// those (with take_checks_carry) the ones can_carry_from passes, when any does
std::vector<Eigen::Isometry3d> take_goals(const SkillPlanner& planner, const World& world,
                                          const TowerRules& rules_after, const TurnDef& def, uint32_t block,
                                          const Eigen::Vector3d& size, const TakePlan& take);
// and can the stacker's free move over the pushed-out end be planned from
// where it stands now, the pusher at home (the search of the approach, with
// nothing started)? nullopt: it can; else why not
std::optional<SkillError> can_approach_pushed(const SkillPlanner& planner, const World& world,
                                              const TowerRules& rules_after, const TurnDef& def, uint32_t block,
                                              const BlockState& b, const Eigen::Vector3d& push_dir_W, double depth,
                                              const std::set<uint32_t>& line_skip);

// where the push left the block, against the poses can_take_pushed planned
// the take for (its start pose `X_WB0` moved `depth` to `depth + slide`
// along `push_dir_W`, not turned): the words for a block turned more than
// 2 degrees, moved more than 1.5 mm sideways or up or down, or pushed 2 mm short of or
// past that range (e.g. "turned it 8.6 degrees and moved it 3.2 mm sideways");
// nullopt when it lies as planned
std::optional<std::string> pushed_astray(const Eigen::Isometry3d& X_WB0, const Eigen::Isometry3d& X_WB,
                                         const Eigen::Vector3d& push_dir_W, double depth, double slide);

// how far along `push_dir_W` the level under `block` holds it up: the
// furthest edge of that level's blocks (where they lie), from the block's
// centre. A block pushed out further than this tips over that edge before
// the cup can take it (e.g. over a level left with only its middle block).
// nullopt on the bottom level (the pedestal holds it) and with no block
// under it
std::optional<double> support_reach(const World& world, const TowerRules& rules, uint32_t block,
                                    const Eigen::Vector3d& push_dir_W);

// what the cup found on the block
enum class GripVerdict {
  kHeld,       // the block is in the cup
  kOther,      // the cup holds another block
  kPress,      // nothing yet, past the timeout: press the cup a little lower (once)
  kMissed,     // nothing, and pressed already
  kWaiting,    // nothing yet
};

class TakeSkill {
 public:
  // `skip`: the block and the levels next to it (the cup works right beside them)
  TakeSkill(World& world, SkillPlanner& planner, const TowerRules& rules, const TurnDef& def, uint32_t block,
            const Eigen::Vector3d& push_dir_W, std::set<uint32_t> skip);

  // the free move over the protruding end (once it succeeded, started() holds)
  std::optional<SkillError> approach();
  bool started() const { return started_; }
  std::optional<SkillError> descend();
  void grip();  // suction on
  // the grip after `t` s of suction; `held` the other block when kOther
  GripVerdict watch_grip(double t, uint32_t* held) const;
  // the end may sit a little lower than planned (the block tilts on a light level): the cup comes down a few mm more
  std::optional<SkillError> press();
  std::optional<SkillError> pull();  // from here on the block has left the tower
  // while pulling: another block moved or tilted too much (it is dragged
  // along), nullopt while the tower holds still
  std::optional<Disturbance> pull_disturbed() const;
  // the pull undone: back along it to where it began, the block still held
  // (once there, the block is in the tower again, as pushed out). The blocks
  // the pull dragged along (moved over kDraggedAlong) may be touched: the
  // block going back takes them back with it
  std::optional<SkillError> put_back();
  std::optional<SkillError> lift();
  bool pulled() const { return pulled_; }

 private:
  World& world_;
  SkillPlanner& planner_;
  const TowerRules& rules_;
  const TurnDef& def_;
  uint32_t block_;
  Eigen::Vector3d push_dir_W_;
  std::set<uint32_t> skip_;
  Eigen::Isometry3d grip_X_WT_ = Eigen::Isometry3d::Identity();
  bool started_ = false;  // the approach set off
  bool pressed_ = false;  // the cup came down a little more once
  bool pulled_ = false;   // the block has begun to leave the tower
  TowerWatch pull_watch_;  // every other block, from the start of the pull
  Eigen::Isometry3d pull_start_X_WT_ = Eigen::Isometry3d::Identity();
};

}  // namespace jenga::game
