// The suction cup: when switched on with the cup face on a block face, a
// fixed joint between the cup's link and the block stands for the vacuum;
// its constraint force is measured every step and the grip breaks above the
// hold force. The joint is made from canonical body states that are kept, so
// a restored world rebuilds exactly the same joint (see world_state.cpp).
#include <cmath>

#include "engine/physics/world_impl.h"

namespace jenga::physics_detail {

namespace {

// the cup must face the block within this tilt: a tilted cup loses its seal
constexpr double kMaxCupTilt = 20.0 * M_PI / 180.0;

// the block whose face the cup is on, or -1
int block_under_cup(const World::Impl& w, const Arm& arm) {
  const Eigen::Isometry3d X_WT = link_pose(arm, kNumJoints) * arm.X_L6F * arm.tool.X_FT;
  const double engage = w.scene.suction.engage_distance;
  int best = -1;
  double best_gap = engage;
  for (size_t i = 0; i < w.blocks.size(); ++i) {
    const Block& b = w.blocks[i];
    const Eigen::Isometry3d X_WB = body_pose(b.body);
    const Eigen::Vector3d p_B = X_WB.inverse() * X_WT.translation();
    const Eigen::Vector3d z_B = X_WB.linear().transpose() * X_WT.linear().col(2);
    const Eigen::Vector3d half = 0.5 * b.size;
    for (int axis = 0; axis < 3; ++axis) {
      for (double sign : {-1.0, 1.0}) {
        // the face with outward normal sign * e_axis; the cup points into it
        if (-sign * z_B[axis] < std::cos(kMaxCupTilt)) continue;
        const double gap = std::abs(sign * p_B[axis] - half[axis]);
        bool inside = true;
        for (int k = 0; k < 3; ++k)
          if (k != axis && std::abs(p_B[k]) > half[k]) inside = false;
        if (inside && gap <= best_gap) {
          best_gap = gap;
          best = static_cast<int>(i);
        }
      }
    }
  }
  return best;
}

}  // namespace

void make_grip(World::Impl& w, Arm& arm, int block) {
  dBodyID cup = arm.body[kNumJoints - 1];
  dBodyID blk = w.blocks[static_cast<size_t>(block)].body;
  arm.grip = dJointCreateFixed(w.world, nullptr);
  dJointAttach(arm.grip, cup, blk);
  // the fixed joint stores the bodies' relative pose of this moment
  dJointSetFixed(arm.grip);
  // compliance (SuctionDef): a spring k and damper c through the joint's
  // ERP = h k / (h k + c) and CFM = 1 / (h k + c) (ODE manual, "How To Use ERP and CFM")
  const double k = w.scene.suction.grip_stiffness, c = w.scene.suction.grip_damping, h = w.scene.physics.dt;
  if (k > 0.0) {
    dJointSetFixedParam(arm.grip, dParamERP, h * k / (h * k + c));
    dJointSetFixedParam(arm.grip, dParamCFM, 1.0 / (h * k + c));
  }
  dJointSetFeedback(arm.grip, &arm.grip_fb);
  arm.held = block;
  dBodyEnable(blk);
  w.blocks[static_cast<size_t>(block)].idle_steps = 0;
}

void destroy_grip(Arm& arm) {
  if (arm.grip) dJointDestroy(arm.grip);
  arm.grip = nullptr;
  arm.held = -1;
  arm.grip_force = 0.0;
}

void update_suction_before_step(World::Impl& w, Arm& arm) {
  if (!arm.has_cup || !arm.suction_on || arm.held >= 0 || arm.drop_latched) return;
  const int block = block_under_cup(w, arm);
  if (block < 0) return;
  dBodyID cup = arm.body[kNumJoints - 1];
  dBodyID blk = w.blocks[static_cast<size_t>(block)].body;
  // canonical states first, so that a restore can rebuild this very joint
  arm.grip_cup = capture_body(cup);
  arm.grip_block = capture_body(blk);
  make_grip(w, arm, block);
  w.suction_log.push_back({w.step, static_cast<ArmId>(&arm - &w.arms[0]),
                           BlockId{static_cast<uint32_t>(block)}, SuctionEvent::kGripped, 0.0});
}

void update_suction_after_step(World::Impl& w, Arm& arm) {
  if (arm.held < 0) return;
  const Eigen::Vector3d f(arm.grip_fb.f2[0], arm.grip_fb.f2[1], arm.grip_fb.f2[2]);
  arm.grip_force = f.norm();
  if (arm.grip_force > w.scene.suction.hold_force) {
    w.suction_log.push_back({w.step, static_cast<ArmId>(&arm - &w.arms[0]),
                             BlockId{static_cast<uint32_t>(arm.held)}, SuctionEvent::kDropped,
                             arm.grip_force});
    destroy_grip(arm);
    arm.drop_latched = true;
  }
}

}  // namespace jenga::physics_detail
