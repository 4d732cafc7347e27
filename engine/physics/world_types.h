// Values the World hands out: ids instead of ODE handles, measurements, and
// the read-only WorldSnapshot the render thread reads. No ODE here.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "robots/types.h"

namespace jenga {

// a tower block; index = level * 3 + slot of the initial tower
struct BlockId {
  uint32_t index = 0;
  friend bool operator==(BlockId a, BlockId b) { return a.index == b.index; }
};

enum class ArmId : uint8_t { kPusher = 0, kStacker = 1 };
constexpr int kNumArms = 2;
inline int arm_index(ArmId a) {
  return static_cast<int>(a);
}
const char* to_string(ArmId a);

struct JointState {
  JointVector q = JointVector::Zero();      // rad, measured (unwrapped beyond +-pi)
  JointVector qd = JointVector::Zero();     // rad/s
  JointVector tau = JointVector::Zero();    // N m, motor torque of the last step
  JointVector q_ref = JointVector::Zero();  // the command being tracked
  JointVector qd_ref = JointVector::Zero();
};

struct BlockState {
  BlockId id;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // centre, x = long axis
  Eigen::Vector3d size = Eigen::Vector3d::Zero();          // length, width, height (m)
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();           // m/s
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();           // rad/s
  bool awake = false;
};

// what a block touched during the last step
enum class TouchKind : uint8_t { kTable, kPedestal, kBlock, kArmLink, kTool };
struct Touch {
  BlockId block;  // the block touching
  TouchKind other = TouchKind::kTable;
  BlockId other_block;  // when other == kBlock
  int arm = -1;         // when other is kArmLink / kTool: arm_index
  int link = -1;        // link index 1..6 (the tool is on link 6)
};

struct RayHit {
  BlockId block;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();       // hit point
  Eigen::Vector3d normal_W = Eigen::Vector3d::Zero();  // outward face normal at the hit
  double distance = 0.0;                               // along the unit direction (m)
};

// what the guard did after a step: a body went non-finite or exploded and
// the world went back to the last good state
struct GuardEvent {
  uint64_t step = 0;           // the step that went bad
  uint64_t restored_step = 0;  // the step of the state restored
  std::string body;            // e.g. "block 12", "pusher link 3"
  std::string reason;          // "non-finite", "speed 31.2 m/s", ...
};

// why a held block was let go
enum class SuctionEvent : uint8_t { kGripped, kReleased, kDropped };
struct SuctionLog {
  uint64_t step = 0;
  ArmId arm = ArmId::kStacker;
  BlockId block;
  SuctionEvent event = SuctionEvent::kGripped;
  double force = 0.0;  // N, the grip force at the event
};

struct ArmSnapshot {
  std::string name;
  std::string tool;
  JointState joints;
  std::array<Eigen::Isometry3d, kNumJoints + 1> X_WL;      // link frames from the simulated bodies
  Eigen::Isometry3d X_WF = Eigen::Isometry3d::Identity();  // flange
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();  // tool frame (stick tip / cup face)
  Eigen::Vector3d tool_force_W = Eigen::Vector3d::Zero();  // contact force on the tool (N)
  bool suction_on = false;
  std::optional<BlockId> held;
};

// an immutable picture of the world after a step, safe to read on any thread
struct WorldSnapshot {
  uint64_t step = 0;
  double time = 0.0;  // s simulated
  uint64_t state_hash = 0;
  std::vector<BlockState> blocks;
  std::array<ArmSnapshot, kNumArms> arms;
};

}  // namespace jenga
