// POST /api/ik (issues 7 and 9): the handler parses the arm, the pose and
// the seed, asks game::ik_report (game/lab/ik_report.h) for every solution
// against the published snapshot, and turns the report into JSON.
#include <cmath>
#include <cstdio>

#include "game/lab/ik_report.h"
#include "web/api.h"
#include "web/lab_inputs.h"
#include "web/lab_routes.h"
#include "web/plan_jobs.h"
// after Eigen: glibc's resolv.h (through httplib) defines _res, a name Eigen uses
#include <httplib.h>

namespace jenga::web {

namespace {

using nlohmann::json;

json newton_json(const game::NewtonReport& nr) {
  json out = {{"converged", nr.status == IkStatus::kOk},
              {"status", to_string(nr.status)},
              {"iterations", nr.iterations},
              {"restarts", nr.restarts},
              {"error", nr.error},
              {"microseconds", nr.microseconds},
              {"start", joints_json(nr.start)},
              {"message", nr.message}};
  if (nr.q) {
    out["joints"] = joints_json(*nr.q);
    out["singular"] = nr.singular;
  }
  return out;
}

json solution_json(const game::IkReportSolution& s) {
  json row = {{"joints", joints_json(s.q)},
              {"singular", s.singular},
              {"singularity", s.singularity},
              {"sigma_min", std::isfinite(s.sigma_min) ? json(s.sigma_min) : json(nullptr)},
              {"residual", s.residual},
              {"in_limits", s.in_limits},
              {"collision_free", s.collision_free},
              {"distance_from_current", s.distance_from_current}};
  if (!s.collision_free) row["collision"] = s.collision;
  return row;
}

}  // namespace

void register_ik_routes(Router& r) {
  const json e400 = error_response("malformed request (the message names the field)");

  r.room_post(
      "/api/ik",
      {{"summary", "Every closed-form IK solution of a tool pose, and the seed's Newton-Raphson"},
       {"description",
        "Pure kinematics against the published snapshot: each closed-form solution (up to 8) with "
        "its joints "
        "(unwrapped toward the current configuration), singular flag, whether it is within the "
        "joint limits "
        "and free of collision with the scene as published; the one nearest the current "
        "configuration; and "
        "Newton-Raphson from the current configuration (or seed_joints) with its iterations and "
        "time. An "
        "unreachable pose answers 422 saying how far outside the workspace it is."},
       {"requestBody", json_body({{"type", "object"},
                                  {"required", {"arm", "pose"}},
                                  {"properties",
                                   {{"arm", kArmSchema},
                                    {"pose", kPoseSchema},
                                    {"frame", {{"type", "string"}, {"enum", {"world", "base"}}}},
                                    {"seed_joints", kJointsSchema}}}})},
       {"responses",
        {{"200", json_response("solutions, nearest, newton, timings")},
         {"400", e400},
         {"422", error_response("unreachable (with distance_outside, m) or not a rigid pose")}}}},
      [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        GameRuntime& rt = *room;
        json body;
        if (!parse_body(req, res, body)) return;
        const auto arm = read_arm(body, "arm", res);
        if (!arm) return;
        const ArmDef& def = rt.scene().arms[arm_index(*arm)];
        const auto X_WT = read_pose(body, "pose", def.X_WB, res);
        if (!X_WT) return;
        const auto p = rt.published();
        game::IkReportInput in;
        in.q_current = p->snapshot.arms[arm_index(*arm)].joints.q;
        in.q_seed = in.q_current;
        if (body.contains("seed_joints")) {
          const auto s = read_joints(body, "seed_joints", res);
          if (!s) return;
          in.q_seed = *s;
        }
        const ArmModel& model = rt.model();
        in.X_FT = model.tool(def.tool).X_FT;
        in.X_BT = def.X_WB.inverse() * *X_WT;
        const ArmScene scene = rt.arm_scene(*arm, p->snapshot);
        const game::IkReport report = game::ik_report(model, scene.checker, in);

        const json newton = newton_json(report.newton);
        if (report.status == IkStatus::kInvalidInput)
          return set_error(res, 422, "bad_pose", "pose: " + report.message);
        if (report.status == IkStatus::kUnreachable) {
          char words[160];
          std::snprintf(words, sizeof words, "the pose is %.3g mm outside the %s's workspace",
                        1e3 * report.distance_outside, to_string(*arm));
          json out = {
              {"error",
               {{"code", "unreachable"}, {"message", std::string(words) + ": " + report.message}}},
              {"distance_outside", report.distance_outside},
              {"newton", newton},
              {"closed_form_microseconds", report.closed_form_microseconds}};
          return set_json(res, 422, out);
        }
        json rows = json::array();
        for (const game::IkReportSolution& s : report.solutions) rows.push_back(solution_json(s));
        json out = {{"arm", to_string(*arm)},
                    {"target", pose_json(*X_WT)},
                    {"target_base", pose_json(in.X_BT)},
                    {"current", joints_json(in.q_current)},
                    {"solutions", rows},
                    {"only_singular", report.only_singular},
                    {"closed_form_microseconds", report.closed_form_microseconds},
                    {"newton", newton},
                    {"snapshot_step", p->snapshot.step}};
        out["nearest"] = report.nearest ? json(*report.nearest) : json(nullptr);
        set_json(res, 200, out);
      });
}

}  // namespace jenga::web
