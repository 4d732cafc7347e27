#include "web/scene_input.h"

#include <array>

namespace jenga::web {

namespace {
// what every picture has: the table, the pedestal, the arm model
SceneInput table_input(const SceneDef& scene, const ArmModel& model) {
  SceneInput in;
  in.table_size = scene.table_size;
  in.table_top_z = scene.table_top_z;
  in.pedestal_size = scene.pedestal_size;
  in.pedestal_center = scene.pedestal_center;
  in.model = &model;
  return in;
}
}  // namespace

SceneInput snapshot_scene_input(const WorldSnapshot& snap, const SceneDef& scene, const ArmModel& model,
                                const std::vector<uint32_t>& highlighted, const Camera& camera) {
  SceneInput in = table_input(scene, model);
  for (const BlockState& b : snap.blocks) in.blocks.push_back({b.id.index, b.X_WB, b.size});
  for (int a = 0; a < kNumArms; ++a) {
    ArmInput arm;
    arm.name = snap.arms[a].name;
    arm.tool = snap.arms[a].tool;
    arm.q = snap.arms[a].joints.q;
    arm.X_WB = scene.arms[a].X_WB;
    // draw the simulated bodies where they are, not fk(q)
    std::array<Eigen::Isometry3d, kNumJoints + 2> frames;
    for (int i = 0; i <= kNumJoints; ++i) frames[i] = snap.arms[a].X_WL[i];
    frames[kNumJoints + 1] = snap.arms[a].X_WF;
    arm.frames_W = frames;
    in.arms.push_back(arm);
  }
  in.highlighted = highlighted;
  in.camera = camera;
  return in;
}

SceneInput motion_scene_input(const game::MotionFrame& frame, const SceneDef& scene, const ArmModel& model,
                              const Camera& camera) {
  SceneInput in = table_input(scene, model);
  for (const game::MotionBlock& b : frame.blocks) {
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.linear() = b.q_WB.toRotationMatrix();
    X_WB.translation() = b.p_W;
    in.blocks.push_back({b.id, X_WB, b.size});
  }
  for (int a = 0; a < kNumArms; ++a) {
    ArmInput arm;
    arm.name = scene.arms[a].name;
    arm.tool = scene.arms[a].tool;
    arm.q = frame.q[a];
    arm.X_WB = scene.arms[a].X_WB;
    in.arms.push_back(arm);
  }
  in.highlighted = frame.highlighted;
  in.camera = camera;
  return in;
}

}  // namespace jenga::web
