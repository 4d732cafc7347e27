// The UR3 rigs: joint servo tracking and torque measurement.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/physics/world.h"
#include "robots/model_io.h"

namespace jenga {
namespace {

// issue 3: RMS tracking error at 50 % of the UR3 joint speed
constexpr double kTrackingRms = 1e-3;  // rad
constexpr double kSpeedFraction = 0.5;

TEST(ArmRig, TracksASmoothTrajectoryAtHalfSpeed) {
  const SceneDef scene = default_scene_def();
  TowerDef no_tower;
  no_tower.levels =
      0;  // the arm swings freely (the stacker: from its home this sine meets nothing)
  World world(default_arm_model(), scene, no_tower);
  const ArmModel& model = world.model();
  const JointVector q0 = world.joint_state(ArmId::kStacker).q_ref;
  // a sine per joint with peak speed half the limit, its acceleration within
  // the limit: amplitude A, frequency w with A w = v, A w^2 = a
  JointVector A, w;
  for (int j = 0; j < kNumJoints; ++j) {
    const double v = kSpeedFraction * model.limits[static_cast<size_t>(j)].velocity;
    const double a = model.limits[static_cast<size_t>(j)].acceleration;
    w[j] = a / v;
    A[j] = v / w[j];
  }
  auto ref = [&](double t) -> JointVector {
    // 1 - cos starts at rest at q0
    return q0 + (A.array() * (1.0 - (w.array() * t).cos())).matrix();
  };
  const double dt = world.dt();
  const int steps = static_cast<int>(4.0 / dt);
  double sum2 = 0.0;
  double peak_speed_fraction = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    world.command_arm(ArmId::kStacker, ref(t), (ref(t + dt) - ref(t)) / dt);
    world.step();
    const JointState s = world.joint_state(ArmId::kStacker);
    const JointVector e = s.q - ref(t + dt);
    sum2 += e.squaredNorm() / kNumJoints;
    for (int j = 0; j < kNumJoints; ++j)
      peak_speed_fraction = std::max(
          peak_speed_fraction, std::abs(s.qd[j]) / model.limits[static_cast<size_t>(j)].velocity);
  }
  const double rms = std::sqrt(sum2 / steps);
  std::cout << "tracking RMS " << rms * 1e3 << " mrad, peak speed " << peak_speed_fraction * 100
            << " % of limit\n";
  EXPECT_LT(rms, kTrackingRms);
  EXPECT_GT(peak_speed_fraction, 0.45);
  EXPECT_TRUE(world.guard_events().empty());
}

TEST(ArmRig, HoldingStillMeasuresTheGravityTorques) {
  // the motor torques of an arm at rest balance gravity: tau_j = -a_j . sum
  // over the links it carries of (c_i - p_j) x m_i g (the tool on link 6)
  SceneDef scene = default_scene_def();
  scene.physics.arm_sleep_steps = 1000000;  // a sleeping arm measures no torque
  TowerDef no_tower;
  no_tower.levels = 0;
  World world(default_arm_model(), scene, no_tower);
  const ArmModel& model = world.model();
  world.step(100);
  // the solver's jitter makes single-step torques noisy: average them
  constexpr int kAverageSteps = 200;
  std::array<JointVector, kNumArms> tau_mean{JointVector::Zero(), JointVector::Zero()};
  for (int k = 0; k < kAverageSteps; ++k) {
    world.step();
    for (int a = 0; a < kNumArms; ++a)
      tau_mean[static_cast<size_t>(a)] +=
          world.joint_state(static_cast<ArmId>(a)).tau / kAverageSteps;
  }
  const WorldSnapshot snap = world.snapshot();
  for (int a = 0; a < kNumArms; ++a) {
    const ArmSnapshot& arm = snap.arms[static_cast<size_t>(a)];
    const JointVector& tau = tau_mean[static_cast<size_t>(a)];
    const ToolDef& tool = model.tool(arm.tool);
    const Eigen::Vector3d g(0, 0, -scene.physics.gravity);
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Isometry3d& X_WJ = arm.X_WL[static_cast<size_t>(j + 1)];
      const Eigen::Vector3d axis = X_WJ.linear() * model.joint_axis[static_cast<size_t>(j)];
      Eigen::Vector3d moment = Eigen::Vector3d::Zero();
      for (int i = j + 1; i <= kNumJoints; ++i) {
        const LinkDef& link = model.links[static_cast<size_t>(i)];
        const Eigen::Vector3d c = arm.X_WL[static_cast<size_t>(i)] * link.com;
        moment += (c - X_WJ.translation()).cross(link.mass * g);
      }
      const Eigen::Vector3d c_tool = arm.X_WF * (0.5 * tool.X_FT.translation());
      moment += (c_tool - X_WJ.translation()).cross(tool.mass * g);
      const double expected = -axis.dot(moment);
      // the iterative solver's residual on the motor rows, after averaging
      // (single steps scatter by ~1 N m); 0.25 N m is 0.5 % of the shoulder's limit
      constexpr double kTorqueAbs = 0.25;  // N m
      constexpr double kTorqueRel = 0.05;  // of the expected torque
      EXPECT_NEAR(tau[j], expected, kTorqueAbs + kTorqueRel * std::abs(expected))
          << arm.name << " joint " << j + 1;
      EXPECT_LE(std::abs(tau[j]), model.limits[static_cast<size_t>(j)].torque);
    }
    EXPECT_LT((arm.joints.q - arm.joints.q_ref).cwiseAbs().maxCoeff(), kTrackingRms);
  }
}

}  // namespace
}  // namespace jenga
