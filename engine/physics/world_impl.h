// Internals of World: the ODE objects and the bookkeeping around them.
// Included only by engine/physics/*.cpp.
#pragma once

#include <ode/ode.h>

#include <array>
#include <deque>
#include <vector>

#include "engine/physics/world.h"

namespace jenga {

namespace physics_detail {

enum class GeomKind : uint8_t { kTable, kPedestal, kBlock, kArmBase, kArmLink, kTool };

// user data of every geom; `order` is the creation index, used to sort the
// candidate pairs so contacts never depend on the space's internal order
struct GeomTag {
  GeomKind kind = GeomKind::kTable;
  int arm = -1;
  int link = -1;  // 0 = static base, 1..6 moving links (the tool is on link 6)
  int block = -1;
  int order = 0;
};

struct Block {
  dBodyID body = nullptr;
  dGeomID geom = nullptr;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  int idle_steps = 0;
  // pose at the start of the current sleep window
  Eigen::Vector3d anchor_pos = Eigen::Vector3d::Zero();
  Eigen::Quaterniond anchor_quat = Eigen::Quaterniond::Identity();
  // asleep: the awake blocks it touched in the last step (ascending). One
  // of them still awake but no longer touching it may have been its support
  std::vector<uint32_t> awake_touchers;
};

struct Arm {
  ArmDef def;
  ToolDef tool;
  bool has_cup = false;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  std::array<dBodyID, kNumJoints> body{};  // links 1..6 at [0..5]
  std::array<dJointID, kNumJoints> hinge{};
  std::array<dJointFeedback, kNumJoints> hinge_fb{};
  // body origin (centre of mass) in the link frame; body axes = link axes
  std::array<Eigen::Vector3d, kNumJoints> com_L{};
  Eigen::Isometry3d X_L6F = Eigen::Isometry3d::Identity();  // flange in link 6
  // pairs of links (0..6) of this arm that never collide with each other
  std::array<std::array<bool, kNumJoints + 1>, kNumJoints + 1> self_skip{};
  JointVector q_ref = JointVector::Zero();
  JointVector qd_ref = JointVector::Zero();
  JointVector q = JointVector::Zero();  // measured, unwrapped
  JointVector tau = JointVector::Zero();
  JointVector integral = JointVector::Zero();  // servo integral of q_ref - q
  Eigen::Vector3d tool_force_W = Eigen::Vector3d::Zero();
  int idle_steps = 0;  // steps at rest on a still reference
  // suction
  bool suction_on = false;
  bool drop_latched = false;  // after an overload, no new grip until switched off
  int held = -1;
  dJointID grip = nullptr;
  dJointFeedback grip_fb{};
  double grip_force = 0.0;
  BodyState grip_cup, grip_block;
};

// feedback slot of one contact joint that involves a tool
struct ToolContact {
  dJointFeedback fb{};
  int arm = -1;
  bool tool_is_body1 = true;
};

}  // namespace physics_detail

struct World::Impl {
  ArmModel model;
  SceneDef scene;
  TowerDef tower;
  std::vector<BlockPose> layout;

  dWorldID world = nullptr;
  // the world's own (single-threaded) job list: ODE's default one is one per
  // process, and two worlds stepping on two threads corrupt it (rooms, issue 18)
  dThreadingImplementationID threading = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contact_group = nullptr;
  std::deque<physics_detail::GeomTag> tags;  // stable addresses for geom data
  std::vector<physics_detail::Block> blocks;
  std::array<physics_detail::Arm, kNumArms> arms;

  uint64_t instance = 0;  // World::instance
  uint64_t step = 0;
  double time = 0.0;
  double settle_time = 0.0;
  unsigned long rand_seed = 0;

  // per-step scratch
  std::vector<dGeomID> geoms;      // every geom of the space, by GeomTag::order
  std::vector<double> geom_aabbs;  // 6 a geom: min x, max x, min y, max y, min z, max z
  std::vector<dBodyID> geom_bodies;  // each geom's body (null: static)
  std::vector<char> geom_awake;    // on an awake body
  std::vector<std::pair<dGeomID, dGeomID>> pairs;
  std::deque<physics_detail::ToolContact> tool_contacts;
  std::vector<Touch> touches;

  std::vector<GuardEvent> guard_events;
  std::vector<SuctionLog> suction_log;
  WorldState last_good;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl();

  physics_detail::GeomTag& new_tag(physics_detail::GeomTag t) {
    t.order = static_cast<int>(tags.size());
    tags.push_back(t);
    return tags.back();
  }
};

namespace physics_detail {

// once per process and per thread that steps (ODE's requirement)
void ensure_ode_ready();

// arm_rig.cpp
void build_arm(World::Impl& w, int index, const ArmDef& def);
void apply_servo(World::Impl& w, Arm& arm);
void read_arm_after_step(World::Impl& w, Arm& arm);
void wake_arm(Arm& arm);
Eigen::Isometry3d link_pose(const Arm& arm, int link);  // X_WL of link 1..6 from its body

// contacts.cpp
void collide(World::Impl& w);
void read_contacts_after_step(World::Impl& w);
void update_sleep(World::Impl& w);

// suction.cpp
void update_suction_before_step(World::Impl& w, Arm& arm);
void update_suction_after_step(World::Impl& w, Arm& arm);
void make_grip(World::Impl& w, Arm& arm, int block);
void destroy_grip(Arm& arm);

// world_state.cpp
BodyState read_body(dBodyID b);
void write_body(dBodyID b, const BodyState& s);
// reads a body's state and writes its quaternion back (see world_state.cpp)
BodyState capture_body(dBodyID b);
// true if every body is finite and within the guard's limits; else names it
bool bodies_sane(const World::Impl& w, std::string& body, std::string& reason);

// pose helpers
Eigen::Isometry3d body_pose(dBodyID b);
void set_body_pose(dBodyID b, const Eigen::Isometry3d& X);
Eigen::Isometry3d geom_pose(dGeomID g);

}  // namespace physics_detail

}  // namespace jenga
