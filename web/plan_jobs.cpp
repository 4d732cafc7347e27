#include "web/plan_jobs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "game/planning_scene.h"
#include "game/turn_def.h"
#include "robots/kinematics.h"
#include "robots/lie.h"

namespace jenga::web {

namespace {

using nlohmann::json;

planners::ObstacleArm arm_obstacle(const SceneDef& scene, const WorldSnapshot& snap, ArmId arm,
                                   const planners::ArmSpheres& spheres) {
  planners::ObstacleArm o;
  o.spheres = &spheres;
  o.X_WB = scene.arms[arm_index(arm)].X_WB;
  o.q = snap.arms[arm_index(arm)].joints.q;
  o.name = to_string(arm);
  return o;
}

ArmId other(ArmId a) {
  return a == ArmId::kPusher ? ArmId::kStacker : ArmId::kPusher;
}

json stats_json(const planners::PlanStats& s) {
  return {{"iterations", s.rrt.iterations},
          {"start_tree_nodes", s.rrt.start_tree_nodes},
          {"goal_tree_nodes", s.rrt.goal_tree_nodes},
          {"rrt_checks", s.rrt.checks},
          {"rrt_motions", s.rrt.motions},
          {"collision_checks", s.checks},
          {"raw_waypoints", s.raw_waypoints},
          {"waypoints", s.waypoints},
          {"ik_solutions", s.ik_solutions},
          {"ik_free_solutions", s.ik_free_solutions},
          {"planning_ms", 1e3 * s.seconds}};
}

// the API's machine-readable code of a plan's status
const char* status_code(planners::PlanStatus s) {
  switch (s) {
    case planners::PlanStatus::kOk:
      return "ok";
    case planners::PlanStatus::kInvalidInput:
      return "invalid_input";
    case planners::PlanStatus::kStartInCollision:
      return "start_in_collision";
    case planners::PlanStatus::kGoalInCollision:
      return "goal_in_collision";
    case planners::PlanStatus::kGoalUnreachable:
      return "goal_unreachable";
    case planners::PlanStatus::kNoPath:
      return "no_path";
  }
  return "unknown";
}

// words for a failure a user can act on (the planner's message without its
// own "goal in collision: " prefix, which the words repeat)
std::string failure_words(const planners::PlanResult& r) {
  auto rest = [&](const std::string& prefix) {
    return r.message.rfind(prefix, 0) == 0 ? r.message.substr(prefix.size()) : r.message;
  };
  switch (r.status) {
    case planners::PlanStatus::kStartInCollision:
      return "the start is in collision: " + rest("start in collision: ");
    case planners::PlanStatus::kGoalInCollision:
      return "the goal is in collision: " + rest("goal in collision: ");
    case planners::PlanStatus::kGoalUnreachable:
      return "the goal is unreachable: " + r.message;
    case planners::PlanStatus::kNoPath:
      return "no path within the budget: " + r.message;
    default:
      return r.message;
  }
}

}  // namespace

ArmScene::ArmScene(const SceneDef& scene, const WorldSnapshot& snap, ArmId arm,
                   const planners::ArmSpheres& self, const planners::ArmSpheres& other_spheres,
                   double margin)
    : world(game::obstacle_boxes(scene, snap),
            {arm_obstacle(scene, snap, other(arm), other_spheres)}),
      checker(self, scene.arms[arm_index(arm)].X_WB, world, 0.5 * margin),
      motion(checker, margin) {}

std::optional<std::string> ArmScene::segment_collision(const JointVector& a,
                                                       const JointVector& b) const {
  // the validator's samples in order from a, so the first hit is the first contact
  const std::vector<double> samples =
      planners::motion_samples(checker.arm(), a, b, motion.margin());
  for (double s : samples) {
    const JointVector q = a + s * (b - a);
    const planners::CollisionReport rep = checker.first_collision(q);
    if (rep.collision()) {
      const int percent = static_cast<int>(std::lround(100.0 * s));
      return describe(rep, *checker.arm().model, world) + " at " + std::to_string(percent) +
             "% of the way";
    }
  }
  return std::nullopt;
}

std::vector<Eigen::Vector3d> tool_trace(const ArmModel& model, const Eigen::Isometry3d& X_WB,
                                        const Eigen::Isometry3d& X_FT,
                                        const planners::Trajectory& trajectory, double dt) {
  std::vector<Eigen::Vector3d> out;
  if (trajectory.empty()) return out;
  const int n = std::max(1, static_cast<int>(std::ceil(trajectory.duration() / dt)));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(trajectory.duration(), k * dt);
    out.push_back((X_WB * fk(model, trajectory.sample(t).q, X_FT)).translation());
  }
  return out;
}

PlanJobs::PlanJobs(const ArmModel& model, const SceneDef& scene,
                   const planners::ArmSpheres* spheres[kNumArms],
                   std::function<WorldSnapshot()> snapshot, ExecuteFn execute, NotifyFn notify)
    : model_(model),
      scene_(scene),
      snapshot_(std::move(snapshot)),
      execute_(std::move(execute)),
      notify_(std::move(notify)) {
  for (int a = 0; a < kNumArms; ++a) spheres_[a] = spheres[a];
}

PlanJobs::~PlanJobs() {
  stop();
}

void PlanJobs::start() {
  std::lock_guard lock(mutex_);
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { worker(); });
}

void PlanJobs::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::optional<uint64_t> PlanJobs::submit(const PlanJobRequest& request) {
  uint64_t id = 0;
  json event;
  {
    std::lock_guard lock(mutex_);
    if (queue_.size() >= kMaxQueued) return std::nullopt;
    id = next_id_++;
    Job job;
    job.id = id;
    job.request = request;
    if (request.execute) job.execution = "pending";
    jobs_[id] = std::move(job);
    queue_.push_back(id);
    while (jobs_.size() > kKept) jobs_.erase(jobs_.begin());
    event = to_json(jobs_.at(id));
  }
  cv_.notify_all();
  notify_(event);
  return id;
}

std::optional<nlohmann::json> PlanJobs::job_json(uint64_t id) const {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return to_json(it->second);
}

std::optional<std::vector<Eigen::Vector3d>> PlanJobs::trace(uint64_t id) const {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || it->second.trace_W.empty()) return std::nullopt;
  return it->second.trace_W;
}

void PlanJobs::set_execution(uint64_t id, const std::string& state, const std::string& message) {
  json event;
  {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) return;
    it->second.execution = state;
    it->second.execution_message = message;
    event = to_json(it->second);
  }
  notify_(event);
}

nlohmann::json PlanJobs::to_json(const Job& job) const {
  json goal;
  if (const auto* q = std::get_if<JointVector>(&job.request.goal))
    goal = {{"joints", joints_json(*q)}};
  else
    goal = {{"pose", pose_json(std::get<Eigen::Isometry3d>(job.request.goal))}};
  json j = {{"id", job.id},
            {"status", job.status},
            {"arm", to_string(job.request.arm)},
            {"goal", goal},
            {"execute", job.request.execute},
            {"seed", job.request.seed},
            {"max_iterations", job.request.max_iterations},
            {"execution", job.execution}};
  if (!job.execution_message.empty()) j["execution_message"] = job.execution_message;
  if (job.status == "done") j["result"] = job.result;
  return j;
}

void PlanJobs::worker() {
  while (true) {
    uint64_t id = 0;
    Job job;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      id = queue_.front();
      queue_.pop_front();
      const auto it = jobs_.find(id);
      if (it == jobs_.end()) continue;
      it->second.status = "planning";
      job = it->second;
    }
    notify_(to_json(job));
    run(job);
    json event;
    {
      std::lock_guard lock(mutex_);
      const auto it = jobs_.find(id);
      if (it != jobs_.end()) {
        it->second.status = "done";
        it->second.result = job.result;
        it->second.trace_W = job.trace_W;
        if (it->second.execution == "pending" && !job.result.value("ok", false)) {
          it->second.execution = "not started";
          it->second.execution_message = "the plan failed";
        }
        event = to_json(it->second);
      }
    }
    if (!event.is_null()) notify_(event);
    if (job.request.execute && job.result.value("ok", false)) {
      std::vector<JointVector> wps;
      for (const auto& w : job.result["waypoints"]) {
        JointVector q;
        for (int i = 0; i < kNumJoints; ++i) q[i] = w[i].get<double>();
        wps.push_back(q);
      }
      execute_(job.request.arm, std::move(wps), id);
    }
  }
}

void PlanJobs::run(Job& job) {
  const WorldSnapshot snap = snapshot_();
  const ArmId arm = job.request.arm;
  const ArmDef& def = scene_.arms[arm_index(arm)];
  planners::PlanRequest req;
  req.arm.model = &model_;
  req.arm.X_WB = def.X_WB;
  req.arm.tool = def.tool;
  const JointVector q0 = snap.arms[arm_index(arm)].joints.q;
  req.start.assign(q0.data(), q0.data() + kNumJoints);
  if (const auto* q = std::get_if<JointVector>(&job.request.goal))
    req.goal = planners::JointGoal{std::vector<double>(q->data(), q->data() + kNumJoints)};
  else
    req.goal = planners::PoseGoal{std::get<Eigen::Isometry3d>(job.request.goal)};
  req.obstacles = game::obstacle_boxes(scene_, snap);
  req.other_arms.push_back(
      arm_obstacle(scene_, snap, other(arm), *spheres_[arm_index(other(arm))]));
  req.options.seed = job.request.seed;
  req.options.max_iterations = job.request.max_iterations;
  // the same timing as the game's free moves (TurnDef), which move_arm uses too
  const game::TurnDef turn;
  req.options.timing.velocity_scale = turn.velocity_scale;
  req.options.timing.acceleration_scale = turn.acceleration_scale;

  const planners::PlanResult r = planners::plan(req);
  json out = {{"ok", r.ok()},
              {"status", status_code(r.status)},
              {"start", joints_json(q0)},
              {"snapshot_step", snap.step},
              {"stats", stats_json(r.stats)}};
  if (!r.ok()) {
    out["message"] = failure_words(r);
    if (r.status == planners::PlanStatus::kNoPath) out["goal_joints"] = joints_json(r.goal_q);
  } else {
    char words[96];
    std::snprintf(words, sizeof words, "planned: %zu waypoints, %.2f rad, %.2f s", r.path.size(),
                  r.length, r.duration);
    out["message"] = words;
    out["goal_joints"] = joints_json(r.goal_q);
    out["length"] = r.length;
    out["duration"] = r.duration;
    json wps = json::array();
    for (const JointVector& q : r.path) wps.push_back(joints_json(q));
    out["waypoints"] = wps;
    const Eigen::Isometry3d X_FT = model_.tool(def.tool).X_FT;
    job.trace_W = tool_trace(model_, def.X_WB, X_FT, r.trajectory);
    json trace = json::array();
    for (const Eigen::Vector3d& p : job.trace_W) trace.push_back({p.x(), p.y(), p.z()});
    out["trace"] = trace;
    out["goal_tool_pose"] = pose_json(def.X_WB * fk(model_, r.goal_q, X_FT));
  }
  job.result = out;
}

}  // namespace jenga::web
