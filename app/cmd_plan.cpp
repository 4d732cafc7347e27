// jenga plan: one motion plan of one arm against the default scene (table,
// pedestal, the nominal tower of --levels levels, the other arm at its home
// configuration), printed as JSON. The scene comes from assets/scene.json
// through engine/physics/scene_def.h; planners/ itself sees boxes only.
#include <cmath>
#include <iostream>
#include <memory>

#include "app/command.h"
#include "app/json_util.h"
#include "engine/physics/scene_def.h"
#include "planners/planner.h"
#include "robots/lie.h"
#include "robots/model_io.h"

namespace jenga::app {

namespace {

struct PlanArgs {
  std::string arm = "pusher";
  std::vector<double> goal_joints;
  std::vector<double> goal_pose;
  std::vector<double> start;
  int levels = -1;
  uint64_t seed = 1;
  int iterations = 20000;
  double margin = 0.002;
  double dt = 0.0;
  bool no_other_arm = false;
};

std::vector<planners::ObstacleBox> scene_obstacles(const SceneDef& scene, const TowerDef& tower) {
  std::vector<planners::ObstacleBox> out;
  planners::ObstacleBox table;
  table.X_WO.translation() = Eigen::Vector3d(0, 0, scene.table_top_z - 0.5 * scene.table_size.z());
  table.half_extents = 0.5 * scene.table_size;
  table.name = "table";
  out.push_back(table);
  planners::ObstacleBox pedestal;
  pedestal.X_WO.translation() = Eigen::Vector3d(scene.pedestal_center.x(), scene.pedestal_center.y(),
                                                scene.table_top_z + 0.5 * scene.pedestal_size.z());
  pedestal.half_extents = 0.5 * scene.pedestal_size;
  pedestal.name = "pedestal";
  out.push_back(pedestal);
  for (const BlockPose& b : nominal_tower_layout(tower, scene)) {
    planners::ObstacleBox box;
    box.X_WO = b.X_WB;
    box.half_extents = 0.5 * b.size;
    box.id = static_cast<int>(b.id);
    box.name = "block " + std::to_string(b.id);
    out.push_back(box);
  }
  return out;
}

nlohmann::json stats_json(const planners::PlanStats& s) {
  return {{"iterations", s.rrt.iterations},
          {"start_tree_nodes", s.rrt.start_tree_nodes},
          {"goal_tree_nodes", s.rrt.goal_tree_nodes},
          {"rrt_checks", s.rrt.checks},
          {"rrt_motions", s.rrt.motions},
          {"rrt_seconds", s.rrt.seconds},
          {"checks", s.checks},
          {"raw_waypoints", s.raw_waypoints},
          {"waypoints", s.waypoints},
          {"ik_solutions", s.ik_solutions},
          {"ik_free_solutions", s.ik_free_solutions},
          {"seconds", s.seconds}};
}

std::function<int()> setup_plan(CLI::App& cmd) {
  auto args = std::make_shared<PlanArgs>();
  cmd.add_option("--arm", args->arm, "pusher or stacker")->capture_default_str();
  auto* gj = cmd.add_option("--goal-joints", args->goal_joints, "goal joint angles Q1..Q6 (rad)")->expected(6);
  auto* gp = cmd.add_option("--goal-pose", args->goal_pose, "goal tool pose X Y Z R P Y (world frame, m and rad)")->expected(6);
  gj->excludes(gp);
  cmd.add_option("--start", args->start, "start joint angles (default: the arm's q_home from scene.json)")->expected(6);
  cmd.add_option("--levels", args->levels, "tower levels (default: scene.json)");
  cmd.add_option("--seed", args->seed, "planner seed")->capture_default_str();
  cmd.add_option("--iterations", args->iterations, "RRT-Connect iteration budget")->capture_default_str();
  cmd.add_option("--margin", args->margin, "m of sphere travel between motion checks")->capture_default_str();
  cmd.add_option("--dt", args->dt, "also print the trajectory sampled every dt seconds");
  cmd.add_flag("--no-other-arm", args->no_other_arm, "leave the other arm out of the obstacles");
  return [args] {
    if (args->goal_joints.empty() && args->goal_pose.empty()) throw BadInput("one of --goal-joints or --goal-pose is required");
    if (args->arm != "pusher" && args->arm != "stacker") throw BadInput("--arm: expected pusher or stacker, got '" + args->arm + "'");
    const ArmModel& model = default_arm_model();
    SceneDef scene;
    try {
      scene = default_scene_def();
    } catch (const SceneError& e) {
      throw BadInput(e.what());
    }
    TowerDef tower = scene.tower;
    if (args->levels >= 0) tower.levels = args->levels;
    const int self = args->arm == "pusher" ? 0 : 1;
    if (static_cast<int>(scene.arms.size()) < 2) throw BadInput("scene.json: two arms expected");
    const ArmDef& arm = scene.arms[self];
    const ArmDef& other = scene.arms[1 - self];

    planners::PlanRequest req;
    req.arm = {&model, arm.X_WB, arm.tool, {}};
    req.start = args->start.empty() ? std::vector<double>(arm.q_home.data(), arm.q_home.data() + kNumJoints) : args->start;
    if (!args->goal_joints.empty()) {
      req.goal = planners::JointGoal{args->goal_joints};
    } else {
      const auto& p = args->goal_pose;
      for (double v : p)
        if (!std::isfinite(v)) throw BadInput("--goal-pose: not finite");
      req.goal = planners::PoseGoal{make_pose({p[0], p[1], p[2]}, {p[3], p[4], p[5]})};
    }
    try {
      req.obstacles = scene_obstacles(scene, tower);
    } catch (const SceneError& e) {
      throw BadInput(std::string("--levels: ") + e.what());
    }
    const planners::ArmSpheres other_spheres = planners::build_arm_spheres(model, other.tool);
    if (!args->no_other_arm) req.other_arms.push_back({&other_spheres, other.X_WB, other.q_home, other.name});
    req.options.seed = args->seed;
    req.options.max_iterations = args->iterations;
    req.options.margin = args->margin;

    const planners::PlanResult r = planners::plan(req);
    nlohmann::json out;
    out["arm"] = arm.name;
    out["tool"] = arm.tool;
    out["status"] = planners::to_string(r.status);
    out["message"] = r.message;
    out["levels"] = tower.levels;
    out["seed"] = args->seed;
    out["start"] = req.start;
    if (r.ok() || r.status == planners::PlanStatus::kNoPath) out["goal_q"] = to_json_vector(r.goal_q);
    out["stats"] = stats_json(r.stats);
    if (r.ok()) {
      out["length_rad"] = r.length;
      out["duration_s"] = r.duration;
      nlohmann::json path = nlohmann::json::array();
      for (const JointVector& q : r.path) path.push_back(to_json_vector(q));
      out["path"] = path;
      nlohmann::json knots = nlohmann::json::array();
      for (const planners::TrajectoryKnot& k : r.trajectory.knots())
        knots.push_back({{"t", k.t}, {"q", to_json_vector(k.q)}, {"qd", to_json_vector(k.qd)}});
      out["trajectory"] = {{"interpolation", "cubic Hermite between knots"}, {"knots", knots}};
      if (args->dt > 0.0) {
        nlohmann::json samples = nlohmann::json::array();
        const int n = static_cast<int>(std::ceil(r.duration / args->dt));
        for (int k = 0; k <= n; ++k) {
          const double t = std::min(r.duration, k * args->dt);
          const planners::TrajectorySample s = r.trajectory.sample(t);
          samples.push_back({{"t", t}, {"q", to_json_vector(s.q)}, {"qd", to_json_vector(s.qd)}});
        }
        out["samples"] = samples;
      }
    }
    if (r.collision.collision()) out["collision"] = r.message;
    std::cout << out.dump(2) << "\n";
    switch (r.status) {
      case planners::PlanStatus::kOk: return kExitOk;
      case planners::PlanStatus::kInvalidInput: throw BadInput(r.message);
      case planners::PlanStatus::kGoalUnreachable: return kExitUnreachable;
      default: return kExitFailure;
    }
  };
}

const bool kPlan = register_command({"plan", "a collision-free timed motion plan of one arm, as JSON", 20, setup_plan});

}  // namespace

}  // namespace jenga::app
