// A UR3 rig in ODE: one rigid body per moving link (masses and inertias from
// ur3.json), hinge joints on the model's screw axes, capsule collision shapes
// per link, the tool on link 6, and a velocity servo per joint through the
// hinge's motor (dParamVel / dParamFMax with the UR3 torque limits).
#include <cmath>

#include "engine/physics/world_impl.h"
#include "robots/kinematics.h"
#include "robots/lie.h"

namespace jenga::physics_detail {

namespace {

// a capsule (or a sphere when its ends meet) attached to `body`, ends given
// in the body frame
dGeomID attach_capsule(World::Impl& w, dBodyID body, const Eigen::Vector3d& a_b,
                       const Eigen::Vector3d& b_b, double radius) {
  const Eigen::Vector3d d = b_b - a_b;
  const double length = d.norm();
  // shorter than this a capsule is a sphere: ODE's capsule needs an axis
  constexpr double kMinCapsuleLength = 1e-6;
  dGeomID g;
  if (length < kMinCapsuleLength) {
    g = dCreateSphere(w.space, radius);
  } else {
    g = dCreateCapsule(w.space, radius, length);
  }
  if (body) dGeomSetBody(g, body);
  const Eigen::Vector3d mid = 0.5 * (a_b + b_b);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (length >= kMinCapsuleLength)
    R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d / length).toRotationMatrix();
  dMatrix3 dR;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) dR[r * 4 + c] = R(r, c);
    dR[r * 4 + 3] = 0.0;
  }
  if (body) {
    dGeomSetOffsetPosition(g, mid.x(), mid.y(), mid.z());
    dGeomSetOffsetRotation(g, dR);
  } else {
    dGeomSetPosition(g, mid.x(), mid.y(), mid.z());
    dGeomSetRotation(g, dR);
  }
  return g;
}

Eigen::Matrix3d point_inertia(double m, const Eigen::Vector3d& d) {
  return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

// geoms of arm `index` grouped by link, for the self-collision check
using LinkGeoms = std::array<std::vector<dGeomID>, kNumJoints + 1>;

bool links_touch(const std::vector<dGeomID>& a, const std::vector<dGeomID>& b) {
  dContactGeom c[1];
  for (dGeomID ga : a)
    for (dGeomID gb : b)
      if (dCollide(ga, gb, 1, c, sizeof(dContactGeom)) > 0) return true;
  return false;
}

void mark_touching_links(Arm& arm, const LinkGeoms& geoms) {
  for (int i = 0; i <= kNumJoints; ++i)
    for (int j = i + 1; j <= kNumJoints; ++j)
      if (links_touch(geoms[static_cast<size_t>(i)], geoms[static_cast<size_t>(j)]))
        arm.self_skip[static_cast<size_t>(i)][static_cast<size_t>(j)] =
            arm.self_skip[static_cast<size_t>(j)][static_cast<size_t>(i)] = true;
}

void place_links(Arm& arm, const ArmModel& model, const JointVector& q) {
  const LinkPoses links = fk_links(model, q);
  for (int i = 1; i <= kNumJoints; ++i) {
    const Eigen::Isometry3d X_WBody = arm.X_WB * links.X_BL[static_cast<size_t>(i)] *
                                      Eigen::Translation3d(arm.com_L[static_cast<size_t>(i - 1)]);
    set_body_pose(arm.body[static_cast<size_t>(i - 1)], X_WBody);
    dBodySetLinearVel(arm.body[static_cast<size_t>(i - 1)], 0, 0, 0);
    dBodySetAngularVel(arm.body[static_cast<size_t>(i - 1)], 0, 0, 0);
  }
}

}  // namespace

Eigen::Isometry3d link_pose(const Arm& arm, int link) {
  return body_pose(arm.body[static_cast<size_t>(link - 1)]) *
         Eigen::Translation3d(-arm.com_L[static_cast<size_t>(link - 1)]);
}

void build_arm(World::Impl& w, int index, const ArmDef& def) {
  const ArmModel& model = w.model;
  Arm& arm = w.arms[static_cast<size_t>(index)];
  arm.def = def;
  arm.tool = model.tool(def.tool);
  arm.has_cup = arm.tool.name == "suction";
  arm.X_WB = def.X_WB;
  arm.X_L6F = model.M_link[kNumJoints].inverse() * model.M_flange;
  LinkGeoms geoms;

  // link 0, the base, is bolted to the table: static geoms
  for (const Capsule& c : model.links[0].collision) {
    const Eigen::Isometry3d X_WL0 = arm.X_WB * model.M_link[0];
    dGeomID g = attach_capsule(w, nullptr, X_WL0 * c.a, X_WL0 * c.b, c.radius);
    GeomTag t;
    t.kind = GeomKind::kArmBase;
    t.arm = index;
    t.link = 0;
    dGeomSetData(g, &w.new_tag(t));
    geoms[0].push_back(g);
  }

  // moving links, built at q = 0 where the hinges take their zero angle
  for (int i = 1; i <= kNumJoints; ++i) {
    const LinkDef& link = model.links[static_cast<size_t>(i)];
    double mass = link.mass;
    Eigen::Vector3d com = link.com;
    Eigen::Matrix3d inertia = link.inertia;
    if (i == kNumJoints) {
      // the tool rides on link 6; its mass sits (approximately) halfway along it
      const Eigen::Vector3d tool_com = arm.X_L6F * (0.5 * arm.tool.X_FT.translation());
      const double m_total = mass + arm.tool.mass;
      const Eigen::Vector3d c = (mass * com + arm.tool.mass * tool_com) / m_total;
      inertia =
          link.inertia + point_inertia(mass, com - c) + point_inertia(arm.tool.mass, tool_com - c);
      mass = m_total;
      com = c;
    }
    arm.com_L[static_cast<size_t>(i - 1)] = com;
    dBodyID body = dBodyCreate(w.world);
    dMass m;
    dMassSetParameters(&m, mass, 0, 0, 0, inertia(0, 0), inertia(1, 1), inertia(2, 2),
                       inertia(0, 1), inertia(0, 2), inertia(1, 2));
    dBodySetMass(body, &m);
    // arms sleep by their own rule (read_arm_after_step), not ODE's
    dBodySetAutoDisableFlag(body, 0);
    dBodySetGyroscopicMode(body, 1);
    arm.body[static_cast<size_t>(i - 1)] = body;
    set_body_pose(body,
                  arm.X_WB * model.M_link[static_cast<size_t>(i)] * Eigen::Translation3d(com));

    auto add = [&](const Capsule& c_L, GeomKind kind) {
      dGeomID g = attach_capsule(w, body, c_L.a - com, c_L.b - com, c_L.radius);
      GeomTag t;
      t.kind = kind;
      t.arm = index;
      t.link = i;
      dGeomSetData(g, &w.new_tag(t));
      geoms[static_cast<size_t>(i)].push_back(g);
    };
    for (const Capsule& c : link.collision) add(c, GeomKind::kArmLink);
    if (i == kNumJoints)
      for (const Capsule& c : arm.tool.collision)
        add({arm.X_L6F * c.a, arm.X_L6F * c.b, c.radius}, GeomKind::kTool);
  }

  for (int j = 0; j < kNumJoints; ++j) {
    dJointID h = dJointCreateHinge(w.world, nullptr);
    dBodyID child = arm.body[static_cast<size_t>(j)];
    dBodyID parent = j == 0 ? nullptr : arm.body[static_cast<size_t>(j - 1)];
    // body 1 = child: the hinge angle and rate are the child's about +axis,
    // the sign of the model's screw axes
    dJointAttach(h, child, parent);
    const Eigen::Vector3d p = arm.X_WB * model.joint_point[static_cast<size_t>(j)];
    const Eigen::Vector3d a = arm.X_WB.linear() * model.joint_axis[static_cast<size_t>(j)];
    dJointSetHingeAnchor(h, p.x(), p.y(), p.z());
    dJointSetHingeAxis(h, a.x(), a.y(), a.z());
    const JointLimits& lim = model.limits[static_cast<size_t>(j)];
    // ODE's hinge stops work within (-pi, pi) only; wider limits (the UR3's
    // +-2 pi) are enforced on the commands instead (World::command_arm)
    if (lim.lower > -M_PI && lim.upper < M_PI) {
      dJointSetHingeParam(h, dParamLoStop, lim.lower);
      dJointSetHingeParam(h, dParamHiStop, lim.upper);
    }
    dJointSetFeedback(h, &arm.hinge_fb[static_cast<size_t>(j)]);
    arm.hinge[static_cast<size_t>(j)] = h;
  }

  // links that touch at the zero or the home configuration never collide
  // with each other (MoveIt's "default" disabled pairs), nor do adjacent links
  for (int i = 0; i < kNumJoints; ++i)
    arm.self_skip[static_cast<size_t>(i)][static_cast<size_t>(i + 1)] =
        arm.self_skip[static_cast<size_t>(i + 1)][static_cast<size_t>(i)] = true;
  mark_touching_links(arm, geoms);
  place_links(arm, model, def.q_home);
  mark_touching_links(arm, geoms);

  arm.q = def.q_home;
  arm.q_ref = def.q_home;
  arm.qd_ref.setZero();
}

void apply_servo(World::Impl& w, Arm& arm) {
  const ServoDef& servo = w.scene.servo;
  for (int j = 0; j < kNumJoints; ++j) {
    const JointLimits& lim = w.model.limits[static_cast<size_t>(j)];
    const double e = arm.q_ref[j] - arm.q[j];
    // a sleeping arm is frozen: its integral must not wind up meanwhile
    if (dBodyIsEnabled(arm.body[0]))
      arm.integral[j] = std::clamp(arm.integral[j] + e * w.scene.physics.dt, -servo.integral_limit,
                                   servo.integral_limit);
    double v = arm.qd_ref[j] + servo.kp * e + servo.ki * arm.integral[j];
    v = std::clamp(v, -lim.velocity, lim.velocity);
    dJointSetHingeParam(arm.hinge[static_cast<size_t>(j)], dParamVel, v);
    dJointSetHingeParam(arm.hinge[static_cast<size_t>(j)], dParamFMax,
                        lim.torque * servo.torque_scale);
  }
}

void wake_arm(Arm& arm) {
  arm.idle_steps = 0;
  for (dBodyID b : arm.body) dBodyEnable(b);
}

void read_arm_after_step(World::Impl& w, Arm& arm) {
  for (int j = 0; j < kNumJoints; ++j) {
    dJointID h = arm.hinge[static_cast<size_t>(j)];
    // the hinge angle wraps at +-pi; follow it continuously
    const double a = dJointGetHingeAngle(h);
    arm.q[j] += wrap_to_pi(a - arm.q[j]);
    // motor torque: the feedback torque on the child about the hinge axis,
    // without the moment of the constraint force acting at the anchor
    const dJointFeedback& fb = arm.hinge_fb[static_cast<size_t>(j)];
    dVector3 anchor, axis;
    dJointGetHingeAnchor(h, anchor);
    dJointGetHingeAxis(h, axis);
    const dReal* c = dBodyGetPosition(arm.body[static_cast<size_t>(j)]);
    const Eigen::Vector3d r(anchor[0] - c[0], anchor[1] - c[1], anchor[2] - c[2]);
    const Eigen::Vector3d f(fb.f1[0], fb.f1[1], fb.f1[2]);
    const Eigen::Vector3d t(fb.t1[0], fb.t1[1], fb.t1[2]);
    arm.tau[j] = Eigen::Vector3d(axis[0], axis[1], axis[2]).dot(t - r.cross(f));
  }
  // an arm resting on a still reference sleeps like a block: holding still
  // costs solver time for nothing. A contact with an awake body wakes it
  // (ODE enables every body joined to an awake one), as does a new command.
  if (!dBodyIsEnabled(arm.body[0])) return;
  // on the reference within this the arm is at rest: the solver leaves a
  // zero-mean joint jitter of ~1e-4 rad (rates of ~0.05 rad/s), so the test
  // is on the error alone, half the 1 mrad tracking target
  constexpr double kRestError = 5e-4;  // rad
  const bool rest = arm.qd_ref.isZero(0.0) &&
                    (arm.q - arm.q_ref).cwiseAbs().maxCoeff() < kRestError && arm.held < 0;
  arm.idle_steps = rest ? arm.idle_steps + 1 : 0;
  if (arm.idle_steps >= w.scene.physics.arm_sleep_steps) {
    for (dBodyID b : arm.body) {
      dBodySetLinearVel(b, 0, 0, 0);
      dBodySetAngularVel(b, 0, 0, 0);
      dBodyDisable(b);
    }
    arm.idle_steps = 0;
  }
}

}  // namespace jenga::physics_detail
