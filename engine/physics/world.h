// The simulated world (ODE inside, pimpl): table, pedestal, a toleranced
// Jenga tower and two UR3 rigs driven by joint motors. The World is used by
// one thread at a time (the sim thread); others read WorldSnapshot values.
// ODE's QuickStep draws from one process-wide random seed: every World keeps
// its own seed and swaps it in around its step, so two worlds stepped in
// turn on one thread stay independent. Never step two worlds in parallel.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "engine/physics/scene_def.h"
#include "engine/physics/world_state.h"
#include "engine/physics/world_types.h"
#include "robots/arm_model.h"

namespace jenga {

class World {
 public:
  // validates the scene and tower (SceneError naming the field) and the arm
  // tools; nothing is built when anything is wrong. `loose` blocks (e.g.
  // scattered on the table for build mode, level = slot = -1) get the ids
  // after the tower's; each must be finite, of positive size, above the
  // table top and over the table.
  World(const ArmModel& model, const SceneDef& scene, const TowerDef& tower,
        const std::vector<BlockPose>& loose = {});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // one fixed step: suction, servos, collision, QuickStep, sleeping, guard
  void step();
  void step(int n);
  double dt() const;
  double time() const;
  uint64_t step_count() const;

  // arms: the servo tracks (q_ref, qd_ref) from the next step on, with
  // v = qd_ref + kp (q_ref - q) through motors limited to the UR3 torques.
  // Give q_ref = the reference at time() and qd_ref = its mean rate over the
  // coming step: a servo on the reference then lands on it after the step.
  // The command holds until the next one.
  // Throws std::invalid_argument for non-finite values or q_ref outside the
  // joint limits (naming the joint).
  void command_arm(ArmId arm, const JointVector& q_ref, const JointVector& qd_ref);
  JointState joint_state(ArmId arm) const;
  Eigen::Isometry3d tool_pose(ArmId arm) const;  // X_WT of the simulated flange
  Eigen::Isometry3d base_pose(ArmId arm) const;  // X_WB of the arm's base
  // contact force the blocks exert on the tool during the last step (N)
  Eigen::Vector3d tool_force(ArmId arm) const;

  // suction (stacker's cup; any arm whose tool is "suction"): while on, the
  // cup grips a block whose face it touches; the grip breaks above the hold
  // force. Throws std::invalid_argument for an arm without a cup.
  void set_suction(ArmId arm, bool on);
  bool suction_on(ArmId arm) const;
  std::optional<BlockId> held_block(ArmId arm) const;
  double grip_force(ArmId arm) const;  // N, constraint force on the held block
  const std::vector<SuctionLog>& suction_log() const;

  // blocks; an unknown id throws std::invalid_argument naming it
  size_t num_blocks() const;
  BlockState block(BlockId id) const;
  std::vector<BlockState> blocks() const;
  int awake_blocks() const;
  // contacts of the last step that involve `id` (or every block when nullopt)
  std::vector<Touch> touches(std::optional<BlockId> id = std::nullopt) const;
  // the layout the tower was built from (toleranced sizes, geometric poses);
  // the World lets it settle at construction (blocks sink into the contact
  // layer and tilt onto their tallest supports, a fraction of a mm), so
  // blocks() at time 0 is the settled tower
  const std::vector<BlockPose>& initial_layout() const;
  double settle_time() const;  // s simulated to settle, before time 0

  // first block along the ray (exact ray-box on the collision boxes)
  std::optional<RayHit> ray_pick(const Eigen::Vector3d& origin_W,
                                 const Eigen::Vector3d& direction_W) const;

  // whole-state capture and exact restore (see world_state.h). A capture
  // may change the live state by an ulp (it writes quaternions back, so the
  // live world equals any restore of it) and becomes the guard's fallback;
  // the guard also captures every guard_snapshot_every steps.
  WorldState capture();
  void restore(const WorldState& state);
  // the state read without touching the world (no write-back, not the
  // guard's fallback): a restore of it may differ from the live world by an
  // ulp of a quaternion. For forks (game/hints.h) that must not change the
  // live game.
  WorldState peek() const;
  // the guard's fallback (the latest capture), and one set in its place: a
  // fork (game/hints.h) takes the live world's with its state, so that its
  // guard, should it fire, falls back where the live world's would (a
  // restore leaves the fallback as it was). The setter checks the state is
  // of this world, as restore does
  WorldState guard_fallback() const;
  void set_guard_fallback(const WorldState& state);
  // 64-bit FNV-1a over the exact bytes of every body's pose and velocity
  uint64_t state_hash() const;
  // the same over every body's pose rounded to 1 um and its quaternion to
  // 1e-6, velocities left out: what stays when the world rests, where the
  // state hash still moves by an ulp whenever the guard's capture writes the
  // quaternions back (every guard_snapshot_every steps). The hints (issue 20)
  // name the tower they are of with it.
  uint64_t rest_key() const;
  // which world of this process this is: no two worlds built in one process
  // get the same number (a moved world keeps its own). Worlds built from the
  // same scene, tower and loose blocks restore each other's states; a fork
  // (game/hints.h) keeps its world for the next state of the live world it
  // was built for
  uint64_t instance() const;
  WorldSnapshot snapshot() const;
  const std::vector<GuardEvent>& guard_events() const;

  const SceneDef& scene() const;
  const TowerDef& tower() const;
  const ArmModel& model() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace jenga
