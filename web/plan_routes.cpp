// POST /api/plan and GET /api/plans/{id} (issue 7): a plan request becomes a
// job of the planner worker (plan_jobs.h); the handler only parses, checks
// and queues, and reads the job's state back.
#include <string>

#include "web/api.h"
#include "web/lab_inputs.h"
#include "web/lab_routes.h"
#include "web/plan_jobs.h"
// after Eigen: glibc's resolv.h (through httplib) defines _res, a name Eigen uses
#include <httplib.h>

namespace jenga::web {

namespace {

using nlohmann::json;

constexpr int kMaxPlanIterations = 200000;  // a bound on one REST plan's budget

std::optional<uint64_t> read_seed(const json& body, httplib::Response& res) {
  if (!body.contains("seed")) return 1;
  const auto v = read_int(body, "seed", 0, 1LL << 53, res);
  if (!v) return std::nullopt;
  return static_cast<uint64_t>(*v);
}

}  // namespace

void register_plan_routes(Router& r) {
  const json e400 = error_response("malformed request (the message names the field)");

  r.room_post(
      "/api/plan",
      {{"summary",
        "Plan a collision-free motion of one arm (queued; the answer gives the plan's id)"},
       {"description",
        "The planner worker plans from the latest published snapshot (the blocks, the other arm "
        "where it "
        "stands) with the closed-form IK for a pose goal and RRT-Connect, then shortcuts and times "
        "the path. "
        "Follow GET /api/plans/{id} or the \"plan\" server-sent events. With execute true a "
        "successful plan is "
        "handed to the simulation, which refuses it if the arm moved meanwhile or a turn started."},
       {"requestBody",
        json_body({{"type", "object"},
                   {"required", {"arm", "goal"}},
                   {"properties",
                    {{"arm", kArmSchema},
                     {"goal",
                      {{"type", "object"},
                       {"description", "joints, or pose (with frame world or base)"},
                       {"properties",
                        {{"joints", kJointsSchema},
                         {"pose", kPoseSchema},
                         {"frame", {{"type", "string"}, {"enum", {"world", "base"}}}}}}}},
                     {"execute", {{"type", "boolean"}}},
                     {"seed", {{"type", "integer"}, {"minimum", 0}}},
                     {"max_iterations",
                      {{"type", "integer"}, {"minimum", 1}, {"maximum", kMaxPlanIterations}}}}}})},
       {"responses",
        {{"202", json_response("{plan: id, status, href}")},
         {"400", e400},
         {"409", error_response("execute while a turn is under way")},
         {"422", error_response("a joint goal out of the limits, or not a rigid pose")},
         {"503", error_response("too many plans queued")}}}},
      [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        GameRuntime& rt = *room;
        json body;
        if (!parse_body(req, res, body)) return;
        const auto arm = read_arm(body, "arm", res);
        if (!arm) return;
        if (!body.contains("goal") || !body["goal"].is_object())
          return set_error(res, 400, "bad_request",
                           "goal: expected {joints: [6]} or {pose: {...}}");
        const json& goal = body["goal"];
        PlanJobRequest job;
        job.arm = *arm;
        if (goal.contains("joints") && goal.contains("pose"))
          return set_error(res, 400, "bad_request", "goal: give joints or pose, not both");
        if (goal.contains("joints")) {
          const auto q = read_joints(goal, "joints", res);
          if (!q || !check_limits(rt.model(), *q, "goal.joints", res)) return;
          job.goal = *q;
        } else if (goal.contains("pose")) {
          const auto X = read_pose(goal, "pose", rt.scene().arms[arm_index(*arm)].X_WB, res);
          if (!X) return;
          job.goal = *X;
        } else {
          return set_error(res, 400, "bad_request",
                           "goal: expected {joints: [6]} or {pose: {...}}");
        }
        if (body.contains("execute")) {
          if (!body["execute"].is_boolean())
            return set_error(res, 400, "bad_request", "execute: expected true or false");
          job.execute = body["execute"].get<bool>();
        }
        const auto seed = read_seed(body, res);
        if (!seed) return;
        job.seed = *seed;
        if (body.contains("max_iterations")) {
          const auto n = read_int(body, "max_iterations", 1, kMaxPlanIterations, res);
          if (!n) return;
          job.max_iterations = static_cast<int>(*n);
        }
        if (job.execute && rt.published()->game.busy())
          return set_error(res, 409, "busy", "a turn is under way: the plan could not be executed");
        const auto id = rt.plans().submit(job);
        if (!id)
          return set_error(
              res, 503, "too_many_plans",
              "at most " + std::to_string(PlanJobs::kMaxQueued) + " plans wait at once; try again");
        rt.set_latest_plan(*id);
        set_json(
            res, 202,
            {{"plan", *id}, {"status", "queued"}, {"href", "/api/plans/" + std::to_string(*id)}});
      });

  r.room_get("/api/plans/{id}",
        {{"summary", "A plan's status and result"},
         {"description",
          "status queued, planning or done; when done, result: ok, status (ok, start_in_collision, "
          "goal_in_collision, goal_unreachable, no_path, ...), message in words, stats "
          "(iterations, tree "
          "sizes, collision checks, planning_ms), length (rad), duration (s), waypoints, the tool "
          "trace "
          "(points in the world); execution: not requested, pending, started, refused (with the "
          "words)."},
         {"responses",
          {{"200", json_response("the plan")}, {"404", error_response("no such plan")}}}},
        [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        GameRuntime& rt = *room;
          const std::string s = req.matches[1];
          if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789") != std::string::npos)
            return set_error(res, 404, "unknown_plan", "no plan '" + s + "'");
          const auto j = rt.plans().job_json(std::stoull(s));
          if (!j) return set_error(res, 404, "unknown_plan", "no plan " + s);
          set_json(res, 200, *j);
        });
}

}  // namespace jenga::web
