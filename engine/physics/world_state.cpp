// Capture, exact restore, state hash and the step guard.
//
// Exactness: ODE keeps each body's quaternion normalised, and
// dBodySetQuaternion normalises again, which may change the last bit (and
// normalisation need not have a fixed point: it can flip between two
// values). So a capture keeps each quaternion as read and writes it back
// through dBodySetQuaternion: the live world then holds exactly what a
// restore of the captured values will produce. The capture changes the live
// state by at most an ulp, at the same steps in every run, so runs stay
// repeatable.
#include <cmath>
#include <cstring>

#include "engine/physics/world_impl.h"

namespace jenga {

using namespace physics_detail;

namespace physics_detail {

BodyState read_body(dBodyID b) {
  BodyState s;
  const dReal* p = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);
  const dReal* v = dBodyGetLinearVel(b);
  const dReal* a = dBodyGetAngularVel(b);
  for (int i = 0; i < 3; ++i) {
    s.pos[static_cast<size_t>(i)] = p[i];
    s.lvel[static_cast<size_t>(i)] = v[i];
    s.avel[static_cast<size_t>(i)] = a[i];
  }
  for (int i = 0; i < 4; ++i) s.quat[static_cast<size_t>(i)] = q[i];
  s.enabled = dBodyIsEnabled(b) != 0;
  return s;
}

void write_body(dBodyID b, const BodyState& s) {
  dBodySetPosition(b, s.pos[0], s.pos[1], s.pos[2]);
  const dQuaternion q = {s.quat[0], s.quat[1], s.quat[2], s.quat[3]};
  dBodySetQuaternion(b, q);
  dBodySetLinearVel(b, s.lvel[0], s.lvel[1], s.lvel[2]);
  dBodySetAngularVel(b, s.avel[0], s.avel[1], s.avel[2]);
  if (s.enabled)
    dBodyEnable(b);
  else
    dBodyDisable(b);
}

BodyState capture_body(dBodyID b) {
  // keep the quaternion as read (the pre-image) and write it back: the live
  // body now holds exactly what a restore of this state will produce
  const BodyState s = read_body(b);
  const dQuaternion q = {s.quat[0], s.quat[1], s.quat[2], s.quat[3]};
  dBodySetQuaternion(b, q);
  return s;
}

bool bodies_sane(const World::Impl& w, std::string& body, std::string& reason) {
  const PhysicsDef& p = w.scene.physics;
  auto check = [&](dBodyID b, const std::string& name) {
    const BodyState s = read_body(b);
    for (double x : s.pos)
      if (!std::isfinite(x)) return reason = "non-finite position", body = name, false;
    for (double x : s.quat)
      if (!std::isfinite(x)) return reason = "non-finite orientation", body = name, false;
    for (size_t i = 0; i < 3; ++i)
      if (!std::isfinite(s.lvel[i]) || !std::isfinite(s.avel[i]))
        return reason = "non-finite velocity", body = name, false;
    const double speed =
        std::sqrt(s.lvel[0] * s.lvel[0] + s.lvel[1] * s.lvel[1] + s.lvel[2] * s.lvel[2]);
    if (speed > p.guard_max_speed)
      return reason = "speed " + std::to_string(speed) + " m/s", body = name, false;
    const double dist = std::sqrt(s.pos[0] * s.pos[0] + s.pos[1] * s.pos[1] + s.pos[2] * s.pos[2]);
    if (dist > p.guard_max_distance)
      return reason = "left the world (" + std::to_string(dist) + " m out)", body = name, false;
    return true;
  };
  for (size_t i = 0; i < w.blocks.size(); ++i)
    if (!check(w.blocks[i].body, "block " + std::to_string(i))) return false;
  for (const Arm& arm : w.arms)
    for (int l = 0; l < kNumJoints; ++l)
      if (!check(arm.body[static_cast<size_t>(l)], arm.def.name + " link " + std::to_string(l + 1)))
        return false;
  return true;
}

}  // namespace physics_detail

namespace {
// the state as it is, read only (the quaternions as ODE holds them)
WorldState read_state(const World::Impl& w) {
  WorldState s;
  s.step = w.step;
  s.time = w.time;
  s.rand_seed = w.rand_seed;
  for (const auto& b : w.blocks) {
    BodyState bs = read_body(b.body);
    bs.idle_steps = b.idle_steps;
    bs.anchor_pos = {b.anchor_pos.x(), b.anchor_pos.y(), b.anchor_pos.z()};
    bs.anchor_quat = {b.anchor_quat.w(), b.anchor_quat.x(), b.anchor_quat.y(), b.anchor_quat.z()};
    bs.awake_touchers = b.awake_touchers;
    s.blocks.push_back(bs);
  }
  for (size_t a = 0; a < w.arms.size(); ++a) {
    const auto& arm = w.arms[a];
    for (dBodyID b : arm.body) s.arm_bodies.push_back(read_body(b));
    ArmServoState& as = s.arms[a];
    as.q_ref = arm.q_ref;
    as.qd_ref = arm.qd_ref;
    as.q_unwrapped = arm.q;
    as.integral = arm.integral;
    as.suction_on = arm.suction_on;
    as.idle_steps = arm.idle_steps;
    as.drop_latched = arm.drop_latched;
    as.held_block = arm.held;
    as.grip_cup = arm.grip_cup;
    as.grip_block = arm.grip_block;
  }
  return s;
}
}  // namespace

WorldState World::capture() {
  Impl& w = *impl_;
  WorldState s = read_state(w);
  // the quaternions as read written back (what capture_body does): the
  // live bodies now hold exactly what a restore of this state will produce
  auto write_back = [](dBodyID b, const BodyState& bs) {
    const dQuaternion q = {bs.quat[0], bs.quat[1], bs.quat[2], bs.quat[3]};
    dBodySetQuaternion(b, q);
  };
  for (size_t i = 0; i < w.blocks.size(); ++i) write_back(w.blocks[i].body, s.blocks[i]);
  size_t k = 0;
  for (const Arm& arm : w.arms)
    for (dBodyID b : arm.body) write_back(b, s.arm_bodies[k++]);
  // a capture is taken after a sane step: the guard's fallback
  w.last_good = s;
  return s;
}

WorldState World::peek() const { return read_state(*impl_); }

WorldState World::guard_fallback() const { return impl_->last_good; }

namespace {

// std::invalid_argument("<what>: captured from a different world (...)") unless `s` has this world's bodies
void check_of_this_world(const World::Impl& w, const WorldState& s, const char* what) {
  if (s.blocks.size() != w.blocks.size() || s.arm_bodies.size() != kNumArms * kNumJoints)
    throw std::invalid_argument(std::string(what) + ": captured from a different world (" +
                                std::to_string(s.blocks.size()) + " blocks, this world has " +
                                std::to_string(w.blocks.size()) + ")");
}

}  // namespace

void World::set_guard_fallback(const WorldState& s) {
  check_of_this_world(*impl_, s, "guard fallback");
  impl_->last_good = s;
}

void World::restore(const WorldState& s) {
  Impl& w = *impl_;
  check_of_this_world(w, s, "state");
  // a non-finite state would reach ODE's collision code, which aborts on NaN
  auto finite = [](const BodyState& b) {
    for (double x : b.pos)
      if (!std::isfinite(x)) return false;
    for (double x : b.quat)
      if (!std::isfinite(x)) return false;
    for (size_t i = 0; i < 3; ++i)
      if (!std::isfinite(b.lvel[i]) || !std::isfinite(b.avel[i])) return false;
    return true;
  };
  for (size_t i = 0; i < s.blocks.size(); ++i)
    if (!finite(s.blocks[i]))
      throw std::invalid_argument("state: blocks[" + std::to_string(i) + "] is not finite");
  for (size_t i = 0; i < s.arm_bodies.size(); ++i)
    if (!finite(s.arm_bodies[i]))
      throw std::invalid_argument("state: arm_bodies[" + std::to_string(i) + "] is not finite");
  for (const ArmServoState& as : s.arms)
    if (as.held_block >= static_cast<int>(w.blocks.size()))
      throw std::invalid_argument("state: held block " + std::to_string(as.held_block) +
                                  " does not exist");
  ensure_ode_ready();
  for (size_t a = 0; a < w.arms.size(); ++a) {
    Arm& arm = w.arms[a];
    const ArmServoState& as = s.arms[a];
    destroy_grip(arm);
    if (as.held_block >= 0) {
      // rebuild the grip from the poses it was made at: the same relative pose
      write_body(arm.body[kNumJoints - 1], as.grip_cup);
      write_body(w.blocks[static_cast<size_t>(as.held_block)].body, as.grip_block);
      arm.grip_cup = as.grip_cup;
      arm.grip_block = as.grip_block;
      make_grip(w, arm, as.held_block);
    }
    arm.q_ref = as.q_ref;
    arm.qd_ref = as.qd_ref;
    arm.q = as.q_unwrapped;
    arm.integral = as.integral;
    arm.suction_on = as.suction_on;
    arm.idle_steps = as.idle_steps;
    arm.drop_latched = as.drop_latched;
    arm.tool_force_W.setZero();
    arm.tau.setZero();
    for (int l = 0; l < kNumJoints; ++l)
      write_body(arm.body[static_cast<size_t>(l)],
                 s.arm_bodies[a * kNumJoints + static_cast<size_t>(l)]);
  }
  for (size_t i = 0; i < w.blocks.size(); ++i) {
    write_body(w.blocks[i].body, s.blocks[i]);
    w.blocks[i].idle_steps = s.blocks[i].idle_steps;
    const auto& ap = s.blocks[i].anchor_pos;
    const auto& aq = s.blocks[i].anchor_quat;
    w.blocks[i].anchor_pos = {ap[0], ap[1], ap[2]};
    w.blocks[i].anchor_quat = Eigen::Quaterniond(aq[0], aq[1], aq[2], aq[3]);
    w.blocks[i].awake_touchers = s.blocks[i].awake_touchers;
  }
  w.step = s.step;
  w.time = s.time;
  w.rand_seed = s.rand_seed;
  w.touches.clear();
  // last_good stays: a restored state is not known to be sane until stepped
}

uint64_t World::state_hash() const {
  // FNV-1a, 64 bit, over the exact bytes of the doubles
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const dReal* v, int n) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(v);
    for (size_t i = 0; i < sizeof(dReal) * static_cast<size_t>(n); ++i) {
      h ^= bytes[i];
      h *= 1099511628211ull;
    }
  };
  auto body = [&](dBodyID b) {
    mix(dBodyGetPosition(b), 3);
    mix(dBodyGetQuaternion(b), 4);
    mix(dBodyGetLinearVel(b), 3);
    mix(dBodyGetAngularVel(b), 3);
  };
  for (const Block& b : impl_->blocks) body(b.body);
  for (const Arm& arm : impl_->arms)
    for (dBodyID b : arm.body) body(b);
  return h;
}

uint64_t World::rest_key() const {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](int64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= static_cast<unsigned char>((static_cast<uint64_t>(v) >> (8 * i)) & 0xffu);
      h *= 1099511628211ull;
    }
  };
  auto body = [&](dBodyID b) {
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const double sign = q[0] < 0 ? -1.0 : 1.0;  // q and -q are one rotation
    for (int k = 0; k < 3; ++k) mix(std::llround(p[k] * 1e6));
    for (int k = 0; k < 4; ++k) mix(std::llround(sign * q[k] * 1e6));
  };
  for (const Block& b : impl_->blocks) body(b.body);
  for (const Arm& arm : impl_->arms)
    for (dBodyID b : arm.body) body(b);
  return h;
}

}  // namespace jenga
