// The whole simulated state of a World as plain values, for capture and
// exact restore: stepping from a restored state reproduces the original run
// bit for bit (same binary). Valid only for the World it came from (same
// scene, tower and model); restore checks the body counts.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "robots/types.h"

namespace jenga {

struct BodyState {
  std::array<double, 3> pos{};
  std::array<double, 4> quat{};  // ODE order w, x, y, z
  std::array<double, 3> lvel{};
  std::array<double, 3> avel{};
  bool enabled = true;
  int idle_steps = 0;                  // the sleep counter of blocks
  std::array<double, 3> anchor_pos{};  // blocks: where the sleep window started
  std::array<double, 4> anchor_quat{};
  std::vector<uint32_t> awake_touchers;  // blocks asleep: the awake blocks touching it
};

struct ArmServoState {
  JointVector q_ref = JointVector::Zero();
  JointVector qd_ref = JointVector::Zero();
  JointVector q_unwrapped = JointVector::Zero();  // continuous joint angles
  JointVector integral = JointVector::Zero();     // the servo's integral of the error
  int idle_steps = 0;                             // steps resting on a still reference (arm sleep)
  bool suction_on = false;
  bool drop_latched = false;  // overloaded: no new grip until switched off
  int held_block = -1;        // block index, -1 = none
  // the poses of cup body and block when the grip was made: the fixed joint
  // is rebuilt from them so that its stored relative pose is identical
  BodyState grip_cup;
  BodyState grip_block;
};

struct WorldState {
  uint64_t step = 0;
  double time = 0.0;
  unsigned long rand_seed = 0;  // ODE's dRandGetSeed()
  std::vector<BodyState> blocks;
  std::vector<BodyState> arm_bodies;  // arm-major, links 1..6
  std::array<ArmServoState, 2> arms;
};

}  // namespace jenga
