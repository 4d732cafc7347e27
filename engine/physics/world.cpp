#include "engine/physics/world.h"

#include <atomic>
#include <cmath>
#include <mutex>

#include "engine/physics/world_impl.h"

namespace jenga {

using namespace physics_detail;

const char* to_string(ArmId a) {
  return a == ArmId::kPusher ? "pusher" : "stacker";
}

namespace physics_detail {

namespace {

// ODE's per-thread data, made on a thread's first use of ODE and freed when
// the thread ends: a server makes a sim thread for every room it opens, and
// the data of each ended thread was otherwise kept for good (issue 18)
struct OdeThreadData {
  OdeThreadData() { dAllocateODEDataForThread(dAllocateMaskAll); }
  ~OdeThreadData() { dCleanupODEAllDataForThread(); }
  OdeThreadData(const OdeThreadData&) = delete;
  OdeThreadData& operator=(const OdeThreadData&) = delete;
};

}  // namespace

// ODE's random numbers (QuickStep's reordering of the constraints draws from
// them) come from one seed per process, so two worlds stepping on two threads
// (rooms, the hints' forks) would disturb each other's draws, and a mutex
// around every QuickStep made them take turns on the CPU. These definitions
// take the place of ODE's own (libode calls dRand, dRandGetSeed and
// dRandSetSeed through its procedure linkage table, and the executable's
// definitions come first): the same generator, the same 32-bit seed (ODE's
// misc.cpp), one per thread. World::step swaps each world's seed in and out.
thread_local uint32_t t_ode_rand_seed = 0;

}  // namespace physics_detail
}  // namespace jenga

extern "C" {
unsigned long dRand() {
  using jenga::physics_detail::t_ode_rand_seed;
  t_ode_rand_seed = t_ode_rand_seed * 1664525u + 1013904223u;
  return t_ode_rand_seed;
}
unsigned long dRandGetSeed() {
  return jenga::physics_detail::t_ode_rand_seed;
}
void dRandSetSeed(unsigned long s) {
  jenga::physics_detail::t_ode_rand_seed = static_cast<uint32_t>(s);
}
}

namespace jenga {
namespace physics_detail {

void ensure_ode_ready() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local OdeThreadData data;
}

Eigen::Isometry3d body_pose(dBodyID b) {
  const dReal* p = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  X.translation() << p[0], p[1], p[2];
  return X;
}

void set_body_pose(dBodyID b, const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetPosition(b, X.translation().x(), X.translation().y(), X.translation().z());
  dBodySetQuaternion(b, dq);
}

Eigen::Isometry3d geom_pose(dGeomID g) {
  const dReal* p = dGeomGetPosition(g);
  const dReal* R = dGeomGetRotation(g);  // 3x4 row-major
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = R[r * 4 + c];
  X.translation() << p[0], p[1], p[2];
  return X;
}

}  // namespace physics_detail

World::Impl::~Impl() {
  if (contact_group) dJointGroupDestroy(contact_group);
  if (space) dSpaceDestroy(space);  // destroys its geoms (cleanup mode)
  if (world) dWorldDestroy(world);  // destroys bodies and joints
  if (threading) dThreadingFreeImplementation(threading);
}

namespace {

dGeomID make_static_box(World::Impl& w, const Eigen::Vector3d& size, const Eigen::Vector3d& center,
                        GeomKind kind) {
  dGeomID g = dCreateBox(w.space, size.x(), size.y(), size.z());
  dGeomSetPosition(g, center.x(), center.y(), center.z());
  GeomTag t;
  t.kind = kind;
  dGeomSetData(g, &w.new_tag(t));
  return g;
}

void check_arm_tools(const ArmModel& model, const SceneDef& scene) {
  for (size_t i = 0; i < scene.arms.size(); ++i) {
    const std::string field = "arms[" + std::to_string(i) + "].tool";
    try {
      (void)model.tool(scene.arms[i].tool);
    } catch (const std::invalid_argument& e) {
      throw SceneError(field + ": " + e.what());
    }
    for (int j = 0; j < kNumJoints; ++j) {
      const double q = scene.arms[i].q_home[j];
      if (!std::isfinite(q) || q < model.limits[j].lower || q > model.limits[j].upper)
        throw SceneError("arms[" + std::to_string(i) + "].q_home[" + std::to_string(j) +
                         "]: outside the joint limits");
    }
  }
  if (scene.arms.size() != kNumArms) throw SceneError("arms: expected two arms (pusher, stacker)");
}

}  // namespace

World::World(const ArmModel& model, const SceneDef& scene, const TowerDef& tower,
             const std::vector<BlockPose>& loose) {
  // validate everything before any ODE object exists: nothing half-built
  auto layout = toleranced_tower_layout(tower, scene);
  check_arm_tools(model, scene);
  for (size_t i = 0; i < loose.size(); ++i) {
    const std::string field = "loose[" + std::to_string(i) + "]";
    const BlockPose& b = loose[i];
    if (!b.X_WB.matrix().allFinite()) throw SceneError(field + ".X_WB: not finite");
    if (!b.size.allFinite() || (b.size.array() <= 0.0).any())
      throw SceneError(field + ".size: every extent must be finite and positive");
    const Eigen::Vector3d p = b.X_WB.translation();
    if (std::abs(p.x()) > 0.5 * scene.table_size.x() ||
        std::abs(p.y()) > 0.5 * scene.table_size.y())
      throw SceneError(field + ".X_WB: not over the table");
    if (p.z() < scene.table_top_z) throw SceneError(field + ".X_WB: below the table top");
    BlockPose bp = b;
    bp.id = static_cast<uint32_t>(layout.size());
    bp.level = bp.slot = -1;
    layout.push_back(bp);
  }
  ensure_ode_ready();

  impl_ = std::make_unique<Impl>();
  Impl& w = *impl_;
  static std::atomic<uint64_t> worlds_built{0};
  w.instance = ++worlds_built;
  w.model = model;
  w.scene = scene;
  w.tower = tower;
  w.layout = std::move(layout);
  const PhysicsDef& p = scene.physics;

  w.world = dWorldCreate();
  w.threading = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(w.world, dThreadingImplementationGetFunctions(w.threading), w.threading);
  dWorldSetGravity(w.world, 0, 0, -p.gravity);
  dWorldSetERP(w.world, p.erp);
  dWorldSetCFM(w.world, p.cfm);
  dWorldSetQuickStepNumIterations(w.world, p.iterations);
  dWorldSetQuickStepW(w.world, p.sor_w);
  // sleeping is done per island in contacts.cpp, where its state is visible
  dWorldSetAutoDisableFlag(w.world, 0);
  dWorldSetContactMaxCorrectingVel(w.world, p.max_correcting_vel);
  dWorldSetContactSurfaceLayer(w.world, p.surface_layer);
  // the simple space (every pair's boxes compared): the pairs are sorted by
  // creation order before contacts are made (contacts.cpp), so any space
  // gives the same contacts and the same steps, and for the 80-odd geoms of
  // the scene this one is the fastest (measured: 11 % less CPU for a hint
  // run than the hash space, sweep-and-prune in between; the same hints to
  // the last bit)
  w.space = dSimpleSpaceCreate(nullptr);
  w.contact_group = dJointGroupCreate(0);

  // table: top face at table_top_z; pedestal on it under the tower
  make_static_box(w, scene.table_size, {0, 0, scene.table_top_z - 0.5 * scene.table_size.z()},
                  GeomKind::kTable);
  make_static_box(w, scene.pedestal_size,
                  {scene.pedestal_center.x(), scene.pedestal_center.y(),
                   scene.table_top_z + 0.5 * scene.pedestal_size.z()},
                  GeomKind::kPedestal);

  for (const BlockPose& bp : w.layout) {
    Block b;
    b.size = bp.size;
    b.body = dBodyCreate(w.world);
    dMass m;
    dMassSetBoxTotal(&m, block_mass(tower, bp.size), bp.size.x(), bp.size.y(), bp.size.z());
    dBodySetMass(b.body, &m);
    // start each block sunk into its supports by the contact layer, where the
    // solver holds resting contacts anyway (level k rests on k + 1 contacts)
    Eigen::Isometry3d X_WB = bp.X_WB;
    if (bp.level >= 0) X_WB.translation().z() -= (bp.level + 1) * p.surface_layer;
    set_body_pose(b.body, X_WB);
    b.geom = dCreateBox(w.space, bp.size.x(), bp.size.y(), bp.size.z());
    dGeomSetBody(b.geom, b.body);
    GeomTag t;
    t.kind = GeomKind::kBlock;
    t.block = static_cast<int>(w.blocks.size());
    dGeomSetData(b.geom, &w.new_tag(t));
    w.blocks.push_back(b);
  }

  for (int i = 0; i < kNumArms; ++i) build_arm(w, i, scene.arms[static_cast<size_t>(i)]);

  // a fixed seed of ODE's solver ordering, from the tower seed, so a World
  // does not depend on what ran before it in the process
  w.rand_seed = static_cast<unsigned long>(tower.seed * 2654435761u + 1);
  capture();

  // a real tower settles when the builder lets go: blocks rest on their
  // tallest neighbours below, tilt by a fraction of a millimetre and come to
  // rest. Let that happen before the world's clock starts, so time 0 shows a
  // tower at rest (asleep) and every later motion is the arms' doing.
  const int settle_steps = static_cast<int>(std::ceil(p.settle_max_time / p.dt));
  for (int i = 0; i < settle_steps && awake_blocks() > 0; ++i) step();
  w.settle_time = w.time;
  w.step = 0;
  w.time = 0.0;
  w.guard_events.clear();
  capture();
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::step() {
  Impl& w = *impl_;
  ensure_ode_ready();
  for (Arm& arm : w.arms) {
    update_suction_before_step(w, arm);
    apply_servo(w, arm);
  }
  collide(w);
  {
    // ODE's solver draws from the thread's random seed (above): each world
    // keeps its own and swaps it in, so that its steps see only its own draws
    const unsigned long outer_seed = dRandGetSeed();
    dRandSetSeed(w.rand_seed);
    dWorldQuickStep(w.world, w.scene.physics.dt);
    w.rand_seed = dRandGetSeed();
    dRandSetSeed(outer_seed);
  }
  read_contacts_after_step(w);
  dJointGroupEmpty(w.contact_group);
  for (Arm& arm : w.arms) {
    read_arm_after_step(w, arm);
    update_suction_after_step(w, arm);
  }
  ++w.step;
  w.time = static_cast<double>(w.step) * w.scene.physics.dt;
  update_sleep(w);

  // guard: never let a non-finite or exploding body reach the next collision
  std::string body, reason;
  if (!bodies_sane(w, body, reason)) {
    GuardEvent e{w.step, w.last_good.step, body, reason};
    restore(w.last_good);
    w.guard_events.push_back(e);
    return;
  }
  if (w.step % static_cast<uint64_t>(w.scene.physics.guard_snapshot_every) == 0) capture();
}

void World::step(int n) {
  for (int i = 0; i < n; ++i) step();
}

uint64_t World::instance() const {
  return impl_->instance;
}

double World::dt() const {
  return impl_->scene.physics.dt;
}
double World::time() const {
  return impl_->time;
}
uint64_t World::step_count() const {
  return impl_->step;
}

void World::command_arm(ArmId a, const JointVector& q_ref, const JointVector& qd_ref) {
  Arm& arm = impl_->arms[static_cast<size_t>(arm_index(a))];
  for (int j = 0; j < kNumJoints; ++j) {
    const std::string name = std::string(to_string(a)) + " joint " + std::to_string(j + 1);
    if (!std::isfinite(q_ref[j])) throw std::invalid_argument("q_ref: " + name + " is not finite");
    if (!std::isfinite(qd_ref[j]))
      throw std::invalid_argument("qd_ref: " + name + " is not finite");
    const JointLimits& lim = impl_->model.limits[j];
    if (q_ref[j] < lim.lower || q_ref[j] > lim.upper)
      throw std::invalid_argument("q_ref: " + name + " outside its limits");
  }
  // a changed command wakes a sleeping arm; the same one again does not
  if (q_ref != arm.q_ref || qd_ref != arm.qd_ref) wake_arm(arm);
  arm.q_ref = q_ref;
  arm.qd_ref = qd_ref;
}

JointState World::joint_state(ArmId a) const {
  const Arm& arm = impl_->arms[static_cast<size_t>(arm_index(a))];
  JointState s;
  s.q = arm.q;
  for (int j = 0; j < kNumJoints; ++j) s.qd[j] = dJointGetHingeAngleRate(arm.hinge[j]);
  s.tau = arm.tau;
  s.q_ref = arm.q_ref;
  s.qd_ref = arm.qd_ref;
  return s;
}

Eigen::Isometry3d World::tool_pose(ArmId a) const {
  const Arm& arm = impl_->arms[static_cast<size_t>(arm_index(a))];
  return link_pose(arm, kNumJoints) * arm.X_L6F * arm.tool.X_FT;
}

Eigen::Isometry3d World::base_pose(ArmId a) const {
  return impl_->arms[static_cast<size_t>(arm_index(a))].X_WB;
}

Eigen::Vector3d World::tool_force(ArmId a) const {
  return impl_->arms[static_cast<size_t>(arm_index(a))].tool_force_W;
}

void World::set_suction(ArmId a, bool on) {
  Arm& arm = impl_->arms[static_cast<size_t>(arm_index(a))];
  if (!arm.has_cup)
    throw std::invalid_argument(std::string("arm: the ") + to_string(a) + "'s tool '" +
                                arm.tool.name + "' has no suction cup");
  if (!on && arm.held >= 0) {
    impl_->suction_log.push_back({impl_->step, a, BlockId{static_cast<uint32_t>(arm.held)},
                                  SuctionEvent::kReleased, arm.grip_force});
    destroy_grip(arm);
  }
  if (!on) arm.drop_latched = false;
  if (on != arm.suction_on) wake_arm(arm);
  arm.suction_on = on;
}

bool World::suction_on(ArmId a) const {
  return impl_->arms[static_cast<size_t>(arm_index(a))].suction_on;
}

std::optional<BlockId> World::held_block(ArmId a) const {
  const Arm& arm = impl_->arms[static_cast<size_t>(arm_index(a))];
  if (arm.held < 0) return std::nullopt;
  return BlockId{static_cast<uint32_t>(arm.held)};
}

double World::grip_force(ArmId a) const {
  return impl_->arms[static_cast<size_t>(arm_index(a))].grip_force;
}
const std::vector<SuctionLog>& World::suction_log() const {
  return impl_->suction_log;
}

size_t World::num_blocks() const {
  return impl_->blocks.size();
}

BlockState World::block(BlockId id) const {
  if (id.index >= impl_->blocks.size())
    throw std::invalid_argument("block: unknown block id " + std::to_string(id.index) +
                                " (the tower has " + std::to_string(impl_->blocks.size()) + ")");
  const Block& b = impl_->blocks[id.index];
  BlockState s;
  s.id = id;
  s.X_WB = body_pose(b.body);
  s.size = b.size;
  const dReal* v = dBodyGetLinearVel(b.body);
  const dReal* av = dBodyGetAngularVel(b.body);
  s.v_W << v[0], v[1], v[2];
  s.w_W << av[0], av[1], av[2];
  s.awake = dBodyIsEnabled(b.body) != 0;
  return s;
}

std::vector<BlockState> World::blocks() const {
  std::vector<BlockState> out;
  out.reserve(impl_->blocks.size());
  for (uint32_t i = 0; i < impl_->blocks.size(); ++i) out.push_back(block(BlockId{i}));
  return out;
}

int World::awake_blocks() const {
  int n = 0;
  for (const Block& b : impl_->blocks) n += dBodyIsEnabled(b.body) ? 1 : 0;
  return n;
}

std::vector<Touch> World::touches(std::optional<BlockId> id) const {
  if (!id) return impl_->touches;
  if (id->index >= impl_->blocks.size())
    throw std::invalid_argument("block: unknown block id " + std::to_string(id->index));
  std::vector<Touch> out;
  for (const Touch& t : impl_->touches)
    if (t.block == *id) out.push_back(t);
  return out;
}

const std::vector<BlockPose>& World::initial_layout() const {
  return impl_->layout;
}
double World::settle_time() const {
  return impl_->settle_time;
}

WorldSnapshot World::snapshot() const {
  const Impl& w = *impl_;
  WorldSnapshot s;
  s.step = w.step;
  s.time = w.time;
  s.state_hash = state_hash();
  s.blocks = blocks();
  for (int i = 0; i < kNumArms; ++i) {
    const Arm& arm = w.arms[static_cast<size_t>(i)];
    ArmSnapshot& a = s.arms[static_cast<size_t>(i)];
    a.name = arm.def.name;
    a.tool = arm.tool.name;
    a.joints = joint_state(static_cast<ArmId>(i));
    a.X_WL[0] = arm.X_WB * w.model.M_link[0];
    for (int l = 1; l <= kNumJoints; ++l) a.X_WL[static_cast<size_t>(l)] = link_pose(arm, l);
    a.X_WF = a.X_WL[kNumJoints] * arm.X_L6F;
    a.X_WT = a.X_WF * arm.tool.X_FT;
    a.tool_force_W = arm.tool_force_W;
    a.suction_on = arm.suction_on;
    if (arm.held >= 0) a.held = BlockId{static_cast<uint32_t>(arm.held)};
  }
  return s;
}

const std::vector<GuardEvent>& World::guard_events() const {
  return impl_->guard_events;
}
const SceneDef& World::scene() const {
  return impl_->scene;
}
const TowerDef& World::tower() const {
  return impl_->tower;
}
const ArmModel& World::model() const {
  return impl_->model;
}

}  // namespace jenga
