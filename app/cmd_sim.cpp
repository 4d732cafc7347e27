// jenga sim: run the physics headless and report how the tower behaved.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/command.h"
#include "engine/physics/scene_def.h"
#include "engine/physics/sim_script.h"
#include "engine/physics/world.h"
#include "robots/model_io.h"

namespace jenga::app {

namespace {

struct SimArgs {
  int levels = 18;
  double seconds = 10.0;
  uint64_t seed = 1;
  std::string script;
};

std::string hex(uint64_t h) {
  char buf[19];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::function<int()> setup_sim(CLI::App& cmd) {
  auto args = std::make_shared<SimArgs>();
  cmd.add_option("--levels", args->levels, "tower levels (3 blocks each)")->capture_default_str();
  cmd.add_option("--seconds", args->seconds, "simulated time (s)")->capture_default_str();
  cmd.add_option("--seed", args->seed, "seed of the blocks' manufacturing tolerances")
      ->capture_default_str();
  cmd.add_option("--script", args->script,
                 "JSON list of timed arm commands (see engine/physics/sim_script.h)");
  return [args] {
    if (!std::isfinite(args->seconds) || args->seconds < 0.0)
      throw BadInput("--seconds: must be a finite number >= 0");
    const ArmModel& model = default_arm_model();
    std::unique_ptr<World> world;
    SimScript script;
    try {
      const SceneDef scene = default_scene_def();
      TowerDef tower = scene.tower;
      tower.levels = args->levels;
      tower.seed = args->seed;
      if (!args->script.empty()) script = load_sim_script(args->script, model);
      world = std::make_unique<World>(model, scene, tower);
    } catch (const std::invalid_argument& e) {
      throw BadInput(e.what());
    }
    ScriptPlayer player(std::move(script));
    const auto start = world->blocks();
    const int steps = static_cast<int>(std::llround(args->seconds / world->dt()));
    double max_disp = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) {
      player.apply(*world);
      world->step();
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // per level: the largest slide (horizontal) and sink (vertical) of its
    // blocks since time 0, so that a solver's creep shows where it builds up
    std::vector<double> slide(static_cast<size_t>(std::max(args->levels, 0)), 0.0);
    std::vector<double> sink(slide.size(), 0.0);
    for (const BlockState& b : world->blocks()) {
      const Eigen::Vector3d d = b.X_WB.translation() - start[b.id.index].X_WB.translation();
      max_disp = std::max(max_disp, d.norm());
      const size_t level = b.id.index / kBlocksPerLevel;
      if (level >= slide.size()) continue;
      slide[level] = std::max(slide[level], std::hypot(d.x(), d.y()));
      sink[level] = std::max(sink[level], std::abs(d.z()));
    }
    nlohmann::json out;
    out["levels"] = args->levels;
    out["seed"] = args->seed;
    out["steps"] = world->step_count();
    out["dt"] = world->dt();
    out["simulated_seconds"] = world->time();
    out["wall_seconds"] = wall;
    out["real_time_factor"] = wall > 0.0 ? world->time() / wall : 0.0;
    out["max_block_displacement_m"] = max_disp;
    out["max_slide_by_level_m"] = slide;
    out["max_sink_by_level_m"] = sink;
    out["awake_blocks"] = world->awake_blocks();
    out["blocks"] = world->num_blocks();
    out["guard_events"] = world->guard_events().size();
    out["state_hash"] = hex(world->state_hash());
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  };
}

const bool kSim = register_command(
    {"sim", "run the physics headless: tower drift, speed, state hash", 30, setup_sim});

}  // namespace

}  // namespace jenga::app
