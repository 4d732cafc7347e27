// Planning for the REST API (issues 7 and 9): handlers never plan. A request
// becomes a job on one planner worker thread, which plans from the latest
// published snapshot (the blocks where physics has them, the other arm where
// it stands) and keeps the result for GET /api/plans/{id}. With `execute`, a
// successful plan is handed to the sim thread as a move_arm of its waypoints,
// which refuses it if the arm has moved meanwhile or a turn has started.
// Also here: the planner's view of a snapshot for one arm, used for the IK
// rows' collision flags and the jog's segment check.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "web/codec.h"  // pose_json, joints_json (the lab routes use them too)
#include "engine/physics/scene_def.h"
#include "engine/physics/world_types.h"
#include "planners/arm_checker.h"
#include "planners/motion_validator.h"
#include "planners/planner.h"

namespace jenga::web {

// the planner's view of a snapshot for `arm`: table, pedestal, every block,
// the other arm frozen where it stands; spheres inflated by margin / 2
struct ArmScene {
  ArmScene(const SceneDef& scene, const WorldSnapshot& snap, ArmId arm,
           const planners::ArmSpheres& self, const planners::ArmSpheres& other,
           double margin = planners::kDefaultMargin);
  ArmScene(const ArmScene&) = delete;  // the checker refers to `world`
  ArmScene& operator=(const ArmScene&) = delete;
  planners::CollisionWorld world;
  planners::ArmChecker checker;
  planners::SphereMotionValidator motion;
  // nullopt when the straight joint segment a -> b is free; else what collides, in words
  std::optional<std::string> segment_collision(const JointVector& a, const JointVector& b) const;
};

// the tool's path in the world along a trajectory, sampled every `dt` (s)
std::vector<Eigen::Vector3d> tool_trace(const ArmModel& model, const Eigen::Isometry3d& X_WB,
                                        const Eigen::Isometry3d& X_FT,
                                        const planners::Trajectory& trajectory, double dt = 0.02);

struct PlanJobRequest {
  ArmId arm = ArmId::kPusher;
  std::variant<JointVector, Eigen::Isometry3d> goal;  // joints, or the tool pose X_WT in the world
  bool execute = false;
  uint64_t seed = 1;
  int max_iterations = 20000;
};

// hands a plan's waypoints to the sim thread (GameRuntime::move_arm)
using ExecuteFn =
    std::function<void(ArmId arm, std::vector<JointVector> waypoints, uint64_t plan_id)>;
// announces a job's change ("plan" server-sent events)
using NotifyFn = std::function<void(const nlohmann::json& event)>;

class PlanJobs {
 public:
  // at most this many jobs wait at once (more: submit refuses)
  static constexpr size_t kMaxQueued = 8;
  // the results of this many jobs are kept (the oldest go first)
  static constexpr size_t kKept = 64;

  PlanJobs(const ArmModel& model, const SceneDef& scene,
           const planners::ArmSpheres* spheres[kNumArms], std::function<WorldSnapshot()> snapshot,
           ExecuteFn execute, NotifyFn notify);
  ~PlanJobs();
  PlanJobs(const PlanJobs&) = delete;
  PlanJobs& operator=(const PlanJobs&) = delete;

  void start();
  void stop();  // the job being planned finishes first (an iteration budget bounds it)

  // the job's id, or nullopt when the queue is full
  std::optional<uint64_t> submit(const PlanJobRequest& request);
  // the job as JSON (status, request, result), nullopt for an unknown id
  std::optional<nlohmann::json> job_json(uint64_t id) const;
  // the tool trace of a finished, successful plan
  std::optional<std::vector<Eigen::Vector3d>> trace(uint64_t id) const;
  // the sim thread says what became of an execution ("started", or the refusal)
  void set_execution(uint64_t id, const std::string& state, const std::string& message);

 private:
  struct Job {
    uint64_t id = 0;
    PlanJobRequest request;
    std::string status = "queued";  // queued, planning, done
    nlohmann::json result;          // when done
    std::vector<Eigen::Vector3d> trace_W;
    std::string execution = "not requested";  // not requested, pending, started, refused
    std::string execution_message;
  };
  void worker();
  void run(Job& job);
  nlohmann::json to_json(const Job& job) const;

  const ArmModel& model_;
  const SceneDef& scene_;
  const planners::ArmSpheres* spheres_[kNumArms];
  std::function<WorldSnapshot()> snapshot_;
  ExecuteFn execute_;
  NotifyFn notify_;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<uint64_t> queue_;
  std::map<uint64_t, Job> jobs_;
  uint64_t next_id_ = 1;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace jenga::web
