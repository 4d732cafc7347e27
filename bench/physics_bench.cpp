// Real-time factor (simulated seconds per CPU second of the stepping thread)
// of the physics World on three scenes, each beside "stock" ODE on the same
// scene: dt 1 ms, 50 iterations, over-relaxation 1.3, no sleeping, no
// contact layer, no settling (the ODE defaults a first integration uses).
//   (a) the standard tower at rest, (b) the whole tower awake (sleeping off),
//   (c) the full scene: the pusher pushing a loose middle block of level 9 at
//       20 mm/s while the stacker swings its joints.
// Counters: x_realtime = simulated s / CPU s; drift_mm = largest block
// displacement over the benchmark's run (a, b).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <limits>
#include <memory>

#include "bench/machine.h"
#include "engine/physics/world.h"
#include "robots/ik.h"
#include "robots/kinematics.h"
#include "robots/model_io.h"

namespace jenga {
namespace {

enum class Mode { kOurs, kOursAwake, kStock };

SceneDef scene_for(Mode mode) {
  SceneDef s = default_scene_def();
  if (mode == Mode::kOursAwake) {
    s.physics.sleep_steps = std::numeric_limits<int>::max();
    s.physics.settle_max_time = 0.0;
  }
  if (mode == Mode::kStock) {
    s.physics.dt = 0.001;
    s.physics.iterations = 50;
    s.physics.sor_w = 1.3;
    s.physics.erp = 0.2;
    s.physics.surface_layer = 0.0;
    s.physics.max_correcting_vel = std::numeric_limits<double>::infinity();
    s.physics.sleep_steps = std::numeric_limits<int>::max();
    s.physics.arm_sleep_steps = std::numeric_limits<int>::max();
    s.physics.settle_max_time = 0.0;
  }
  return s;
}

double max_drift(const std::vector<BlockState>& a, const std::vector<BlockState>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
    d = std::max(d, (a[i].X_WB.translation() - b[i].X_WB.translation()).norm());
  return d;
}

// (a) and (b): the tower standing, arms at home
void BM_Tower(benchmark::State& state, Mode mode) {
  const SceneDef scene = scene_for(mode);
  World world(default_arm_model(), scene, scene.tower);
  const auto start = world.blocks();
  constexpr double kChunk = 1.0;  // s simulated per iteration
  const int steps = static_cast<int>(kChunk / world.dt());
  double simulated = 0.0;
  for (auto _ : state) {
    world.step(steps);
    simulated += kChunk;
  }
  state.counters["x_realtime"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["drift_mm"] = max_drift(start, world.blocks()) * 1e3;
  state.counters["awake"] = world.awake_blocks();
  state.counters["sim_s"] = simulated;
}

// the pusher's tool pose of a push: stick along +y at the face of block 28
Eigen::Isometry3d stick_pose(const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = Eigen::Vector3d(-1, 0, 0);
  X.linear().col(1) = Eigen::Vector3d(0, 0, 1);  // z x x
  X.linear().col(2) = Eigen::Vector3d(0, 1, 0);
  X.translation() = p;
  return X;
}

// joint references along a straight tool line, one per step (closed-form IK,
// nearest solution), as the game's Cartesian segments do
std::vector<JointVector> line(const World& w, const JointVector& q0, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b, double seconds) {
  const ArmModel& m = w.model();
  const AnalyticIk ik(m);
  const Eigen::Isometry3d X_FT = m.tool("stick").X_FT;
  const Eigen::Isometry3d X_BW = w.base_pose(ArmId::kPusher).inverse();
  std::vector<JointVector> qs;
  JointVector q = q0;
  const int n = static_cast<int>(seconds / w.dt());
  for (int k = 0; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    AnalyticIkResult r = ik.solve(X_BW * stick_pose((1 - s) * a + s * b), X_FT);
    const auto i = nearest_solution(m, r.solutions, q);
    if (i) q = r.solutions[*i].q;
    qs.push_back(q);
  }
  return qs;
}

// (c): both arms moving, a push under way. The approach is not timed: the
// state at the start of the push is captured and each iteration restores it
// and pushes for one second.
void BM_FullScene(benchmark::State& state, Mode mode) {
  const SceneDef scene = scene_for(mode);
  TowerDef tower = scene.tower;
  tower.seed = 5;  // its level-9 middle block is loose (see contacts_test)
  World world(default_arm_model(), scene, tower);
  const BlockState b = world.block(BlockId{9 * 3 + 1});
  const Eigen::Vector3d face = b.X_WB.translation() - Eigen::Vector3d(0, 0.5 * b.size.x(), 0);
  const JointVector home = world.joint_state(ArmId::kPusher).q_ref;
  const Eigen::Vector3d tip0 =
      (world.base_pose(ArmId::kPusher) * fk(world.model(), home, world.model().tool("stick").X_FT))
          .translation();
  const auto approach = line(world, home, tip0, face - Eigen::Vector3d(0, 0.002, 0), 1.5);
  const auto push = line(world, approach.back(), face - Eigen::Vector3d(0, 0.002, 0),
                         face + Eigen::Vector3d(0, 0.018, 0), 1.0);  // 20 mm/s
  const double dt = world.dt();
  for (size_t k = 0; k + 1 < approach.size(); ++k) {
    world.command_arm(ArmId::kPusher, approach[k], (approach[k + 1] - approach[k]) / dt);
    world.step();
  }
  const JointVector q_stacker = world.joint_state(ArmId::kStacker).q_ref;
  const WorldState at_push = world.capture();
  double simulated = 0.0;
  for (auto _ : state) {
    world.restore(at_push);
    for (size_t k = 0; k + 1 < push.size(); ++k) {
      world.command_arm(ArmId::kPusher, push[k], (push[k + 1] - push[k]) / dt);
      // the stacker swings its base and elbow joints meanwhile
      const double t = k * dt, w = 3.0, A = 0.15;
      JointVector q = q_stacker, qd = JointVector::Zero();
      q[0] += A * (1 - std::cos(w * t));
      qd[0] = A * w * std::sin(w * t);
      q[2] += A * (1 - std::cos(w * t));
      qd[2] = A * w * std::sin(w * t);
      world.command_arm(ArmId::kStacker, q, qd);
      world.step();
    }
    simulated += (push.size() - 1) * dt;
  }
  state.counters["x_realtime"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["awake"] = world.awake_blocks();
  state.counters["stick_N"] = world.tool_force(ArmId::kPusher).norm();
  state.counters["sim_s"] = simulated;
}

BENCHMARK_CAPTURE(BM_Tower, a_sleeping_tower_ours, Mode::kOurs)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
// stock ODE has no sleeping: its tower is always awake, so (a) and (b) share it
BENCHMARK_CAPTURE(BM_Tower, ab_tower_stock, Mode::kStock)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10);
BENCHMARK_CAPTURE(BM_Tower, b_awake_tower_ours, Mode::kOursAwake)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10);
BENCHMARK_CAPTURE(BM_FullScene, c_full_scene_push_ours, Mode::kOurs)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(BM_FullScene, c_full_scene_push_stock, Mode::kStock)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

}  // namespace
}  // namespace jenga

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  // on stderr, so --benchmark_format=json stays valid JSON on stdout
  std::fprintf(stderr, "machine: %s\n", jenga::bench::machine_description().c_str());
  benchmark::AddCustomContext("machine", jenga::bench::machine_description());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
