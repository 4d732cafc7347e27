// Definitions of the physical scene, free of ODE so that planners, the
// renderer and the game can use them without the simulator:
//  - SceneDef: the world layout and the simulation settings from
//    assets/scene.json (table, pedestal, arm bases, contacts, solver, sleep,
//    servo, suction);
//  - TowerDef: the tower to build (Box2D-style definition with defaults);
//  - the nominal and the toleranced tower layouts (pure functions).
// World frame W: origin at the centre of the table top, z up, SI units.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "robots/types.h"

namespace jenga {

// a bad scene file or definition; the message names the field,
// e.g. "scene.json: physics.dt: must be positive (got -0.001)"
class SceneError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// friction and softness of one kind of contact (ODE surface parameters)
struct ContactDef {
  double mu = 0.4;         // Coulomb friction coefficient
  double bounce = 0.0;     // restitution
  double soft_erp = 0.2;   // error reduction of the contact
  double soft_cfm = 1e-6;  // constraint force mixing (softness), m/N-ish
};

struct PhysicsDef {
  double dt = 0.002;      // s, fixed step
  int iterations = 30;    // QuickStep iterations
  double sor_w = 1.3;     // QuickStep over-relaxation
  double gravity = 9.81;  // m/s^2, along -z
  double erp = 0.2;       // global joint error reduction
  double cfm = 1e-9;      // global constraint force mixing
  int max_contacts = 4;   // contact points per geom pair
  // resting contacts may sink this deep without correction: a contact that
  // flickers between touching and not touching makes a tower jitter
  double surface_layer = 1e-4;      // m
  double max_correcting_vel = 0.1;  // m/s, how fast penetration is pushed out
  ContactDef block_block;           // wood on wood
  ContactDef block_table;           // wood on the table / pedestal
  ContactDef tool_block;            // stick or cup on wood
  ContactDef arm_any;               // any other arm link contact
  // sleeping: a block is idle while it stays within sleep_distance and
  // sleep_angle of where it was `sleep_steps` steps ago and is slower than
  // the speed caps. The solver makes resting blocks rattle (zero-mean, up to
  // ~1 rad/s at 2 ms), so the test is on motion over a window, not on the
  // instantaneous speed. A contact island sleeps when all its blocks are idle.
  double sleep_linear = 0.03;    // m/s, speed cap
  double sleep_angular = 2.0;    // rad/s, speed cap
  double sleep_distance = 3e-4;  // m over the window
  double sleep_angle = 5e-3;     // rad over the window
  int sleep_steps = 25;
  // blocks within this many contacts of a block an arm touches never sleep
  int wake_ring = 2;
  // an awake block this fast wakes the sleeping blocks it touches
  double wake_speed = 0.005;  // m/s
  // an arm holding a still reference sleeps after this many steps on it;
  // a new command or a touch wakes it
  int arm_sleep_steps = 50;
  // guard: a body faster than this, or beyond the bounds, is "exploding"
  double guard_max_speed = 20.0;    // m/s
  double guard_max_distance = 5.0;  // m from the world origin
  int guard_snapshot_every = 250;
  // the tower settles (until asleep, at most this long) before time 0
  double settle_max_time = 3.0;  // s   // steps between good snapshots
};

struct ServoDef {
  // v_cmd = v_ref + kp (q_ref - q) + ki integral(q_ref - q): the motor's
  // target velocity. The integral removes the steady sag the iterative solver
  // leaves on a gravity-loaded chain (1.5 mrad with kp alone at 50 1/s).
  // kp^2 / 4 = ki places both poles at -kp/2 (critically damped).
  double kp = 100.0;             // 1/s
  double ki = 2500.0;            // 1/s^2
  double integral_limit = 0.01;  // rad s, anti-windup bound of the integral
  // fraction of the UR3 torque limit the motor may use (1 = data sheet)
  double torque_scale = 1.0;
};

struct SuctionDef {
  double hold_force = 15.0;  // N: the grip breaks above this force
  // m: the tool frame (cup lip) must be this close to a block face; the cup
  // sphere reaches 2.5 mm beyond it, so a cup resting on a face is in range
  double engage_distance = 0.004;
  // the cup's bellows give: the grip is a spring-damper on the cup-block
  // pose (a fixed joint made soft through its ERP and CFM), so a block
  // slid out between loaded levels follows its contacts instead of being
  // forced along the arm's path and dragging its neighbours. 0 = rigid.
  double grip_stiffness = 300.0;  // N/m (and N m/rad on the rotation rows): 0.5 mm sag under a block
  double grip_damping = 3.0;      // N s/m: damping ratio 0.7 with a 16 g block
};

struct ArmDef {
  std::string name;  // "pusher" or "stacker"
  std::string tool;  // a tool of the arm model: "stick", "suction"
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // base pose
  JointVector q_home = JointVector::Zero();                // rad
};

// Box2D-style definition of a tower with documented defaults (standard Jenga)
struct TowerDef {
  int levels = 18;        // 0 = no tower (build mode: blocks start on the table)
  double length = 0.075;  // m, long axis
  double width = 0.025;   // m
  double height = 0.015;  // m
  double mass = 0.016;    // kg, nominal; each block scales with its volume
  // manufacturing tolerances: each dimension is drawn uniformly in
  // nominal +- amplitude, as real blocks vary by a few tenths of a mm
  double height_tolerance = 0.00015;  // m
  double width_tolerance = 0.0001;    // m
  // nominal gap between neighbouring blocks of a level; must cover the
  // width tolerance so that toleranced blocks never start interpenetrating
  double lateral_gap = 0.0005;  // m
  uint64_t seed = 1;            // of the tolerance draw (std::mt19937_64)
};

struct SceneDef {
  Eigen::Vector3d table_size{1.2, 0.9, 0.04};  // m, full extents
  double table_top_z = 0.0;                    // m
  Eigen::Vector3d pedestal_size{0.14, 0.14, 0.06};
  Eigen::Vector2d pedestal_center{0.0, 0.0};
  int max_levels = 23;       // highest tower both arms reach (checked with the IK)
  TowerDef tower;            // the scene's default tower
  std::vector<ArmDef> arms;  // [0] pusher, [1] stacker
  PhysicsDef physics;
  ServoDef servo;
  SuctionDef suction;

  double pedestal_top_z() const { return table_top_z + pedestal_size.z(); }
};

// reads and validates a scene file; throws SceneError naming the field
SceneDef load_scene_def(const std::string& path);
SceneDef parse_scene_def(const std::string& json_text, const std::string& source);
// assets/scene.json (see asset_path)
SceneDef default_scene_def();

// throws SceneError naming the field (prefix "tower.") when the tower has
// non-finite or non-positive sizes, more levels than the scene allows, or
// does not fit on the pedestal / table
void validate_tower(const TowerDef& tower, const SceneDef& scene);

struct BlockPose {
  uint32_t id = 0;                                         // level * 3 + slot
  int level = 0;                                           // 0 = bottom
  int slot = 0;                                            // 0..2 along the level's cross axis
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // block centre, x = long axis
  Eigen::Vector3d size = Eigen::Vector3d::Zero();          // length, width, height (m)
};

constexpr int kBlocksPerLevel = 3;

// the ideal tower: nominal sizes, levels stacked exactly. Even levels have
// the long axis along world x and slots along y; odd levels are crosswise.
// Validates the tower (SceneError).
std::vector<BlockPose> nominal_tower_layout(const TowerDef& tower, const SceneDef& scene);

// the tower as built: each block's size drawn from the tolerances with
// std::mt19937_64(tower.seed), levels stacked on the tallest block below so
// that no block starts interpenetrating. Validates the tower (SceneError).
std::vector<BlockPose> toleranced_tower_layout(const TowerDef& tower, const SceneDef& scene);

// mass of a block of `size` from the tower's nominal mass and volume
double block_mass(const TowerDef& tower, const Eigen::Vector3d& size);

}  // namespace jenga
