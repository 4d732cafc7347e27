// Lab mode's REST (issue 9) and the IK and planning endpoints of issue 7.
// Handlers parse, validate, compute pure kinematics against the published
// snapshot (IK: microseconds), or enqueue: jogs go to the sim thread, plans
// to the planner worker (plan_jobs.h). No physics and no planning here.
#include "web/lab_routes.h"

#include <chrono>
#include <cmath>

#include "robots/ik.h"
#include "robots/kinematics.h"
#include "robots/lie.h"
#include "web/api.h"
#include "web/plan_jobs.h"
// after Eigen: glibc's resolv.h (through httplib) defines _res, a name Eigen uses
#include <httplib.h>

namespace jenga::web {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int kMaxPlanIterations = 200000;  // a bound on one REST plan's budget

// the arm named by body[key]; errors name `label` (default: key)
std::optional<ArmId> read_arm(const json& body, const std::string& key, httplib::Response& res,
                              std::string label = "") {
  if (label.empty()) label = key;
  if (!body.contains(key)) {
    set_error(res, 400, "bad_request", label + ": missing (pusher or stacker)");
    return std::nullopt;
  }
  const json& v = body[key];
  if (!v.is_string()) {
    set_error(res, 400, "bad_request", label + ": expected a string, pusher or stacker");
    return std::nullopt;
  }
  if (v == "pusher") return ArmId::kPusher;
  if (v == "stacker") return ArmId::kStacker;
  set_error(res, 400, "unknown_arm",
            label + ": no arm '" + v.get<std::string>() + "' (pusher or stacker)");
  return std::nullopt;
}

// `n` finite numbers
std::optional<std::vector<double>> read_numbers(const json& v, const std::string& field, size_t n,
                                                httplib::Response& res) {
  if (!v.is_array() || v.size() != n) {
    set_error(res, 400, "bad_request",
              field + ": expected " + std::to_string(n) + " numbers" +
                  (v.is_array() ? ", got " + std::to_string(v.size()) : ""));
    return std::nullopt;
  }
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) {
      set_error(res, 400, "bad_request",
                field + "[" + std::to_string(i) + "]: expected a finite number");
      return std::nullopt;
    }
    out.push_back(v[i].get<double>());
  }
  return out;
}

std::optional<JointVector> read_joints(const json& body, const std::string& field,
                                       httplib::Response& res, std::string label = "") {
  if (label.empty()) label = field;
  if (!body.contains(field)) {
    set_error(res, 400, "bad_request", label + ": missing (six joint angles, rad)");
    return std::nullopt;
  }
  const auto v = read_numbers(body[field], label, kNumJoints, res);
  if (!v) return std::nullopt;
  return Eigen::Map<const JointVector>(v->data());
}

// 422 naming the joint when q is outside the model's limits
bool check_limits(const ArmModel& model, const JointVector& q, const std::string& field,
                  httplib::Response& res) {
  for (int i = 0; i < kNumJoints; ++i)
    if (q[i] < model.limits[i].lower || q[i] > model.limits[i].upper) {
      set_error(res, 422, "out_of_limits",
                field + "[" + std::to_string(i) + "]: " + std::to_string(q[i]) +
                    " rad is outside joint " + std::to_string(i + 1) + "'s limits [" +
                    std::to_string(model.limits[i].lower) + ", " +
                    std::to_string(model.limits[i].upper) + "]");
      return false;
    }
  return true;
}

// a pose {position, rpy} or {matrix: 4x4 rows}, in the world (default) or the
// arm's base frame ("frame": "base"); returned in the world
std::optional<Eigen::Isometry3d> read_pose(const json& body, const std::string& field,
                                           const Eigen::Isometry3d& X_WB, httplib::Response& res) {
  if (!body.contains(field) || !body[field].is_object()) {
    set_error(res, 400, "bad_request", field + ": expected {position, rpy} or {matrix}");
    return std::nullopt;
  }
  const json& p = body[field];
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (p.contains("matrix")) {
    const json& m = p["matrix"];
    if (!m.is_array() || m.size() != 4) {
      set_error(res, 400, "bad_request", field + ".matrix: expected 4 rows of 4 numbers");
      return std::nullopt;
    }
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      const auto row = read_numbers(m[r], field + ".matrix[" + std::to_string(r) + "]", 4, res);
      if (!row) return std::nullopt;
      for (int c = 0; c < 4; ++c) M(r, c) = (*row)[c];
    }
    if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
      set_error(res, 422, "bad_pose", field + ".matrix: the last row must be [0, 0, 0, 1]");
      return std::nullopt;
    }
    X.matrix() = M;
    if (!is_valid_pose(X)) {
      set_error(res, 422, "bad_pose",
                field + ".matrix: the rotation is not orthonormal with determinant 1");
      return std::nullopt;
    }
  } else {
    if (!p.contains("position")) {
      set_error(res, 400, "bad_request", field + ".position: missing ([x, y, z] in m)");
      return std::nullopt;
    }
    const auto pos = read_numbers(p["position"], field + ".position", 3, res);
    if (!pos) return std::nullopt;
    std::vector<double> rpy = {0, 0, 0};
    if (p.contains("rpy")) {
      const auto r = read_numbers(p["rpy"], field + ".rpy", 3, res);
      if (!r) return std::nullopt;
      rpy = *r;
    }
    X = make_pose({(*pos)[0], (*pos)[1], (*pos)[2]}, {rpy[0], rpy[1], rpy[2]});
  }
  std::string frame = "world";
  if (body.contains("frame")) {
    if (!body["frame"].is_string() || (body["frame"] != "world" && body["frame"] != "base")) {
      set_error(res, 400, "bad_request", "frame: expected \"world\" or \"base\"");
      return std::nullopt;
    }
    frame = body["frame"];
  }
  return frame == "base" ? X_WB * X : X;
}

std::optional<uint64_t> read_seed(const json& body, httplib::Response& res) {
  if (!body.contains("seed")) return 1;
  const auto v = read_int(body, "seed", 0, 1LL << 53, res);
  if (!v) return std::nullopt;
  return static_cast<uint64_t>(*v);
}

json overlays_json(const LabOverlays& o, uint64_t latest_plan) {
  json ghosts = json::array();
  for (const auto& g : o.ghosts)
    ghosts.push_back({{"arm", to_string(g.arm)}, {"joints", joints_json(g.q)}});
  json trace = o.trace ? (o.trace_plan ? json(o.trace_plan) : json(true)) : json(false);
  return {{"spheres", {{"pusher", o.spheres[0]}, {"stacker", o.spheres[1]}}},
          {"screw_axes", {{"pusher", o.screw_axes[0]}, {"stacker", o.screw_axes[1]}}},
          {"ghosts", ghosts},
          {"trace", trace},
          {"latest_plan", latest_plan ? json(latest_plan) : json(nullptr)}};
}

// {pusher: bool, stacker: bool} or one bool for both
bool read_arm_flags(const json& body, const std::string& field, std::array<bool, kNumArms>& flags,
                    httplib::Response& res) {
  const json& v = body[field];
  if (v.is_boolean()) {
    flags = {v.get<bool>(), v.get<bool>()};
    return true;
  }
  if (!v.is_object()) {
    set_error(res, 400, "bad_request",
              field + ": expected true/false or {pusher: bool, stacker: bool}");
    return false;
  }
  for (const auto& [key, value] : v.items()) {
    if (key != "pusher" && key != "stacker") {
      set_error(res, 400, "unknown_arm", field + "." + key + ": no such arm (pusher or stacker)");
      return false;
    }
    if (!value.is_boolean()) {
      set_error(res, 400, "bad_request", field + "." + key + ": expected true or false");
      return false;
    }
    flags[key == "pusher" ? 0 : 1] = value.get<bool>();
  }
  return true;
}

const json kArmSchema = {{"type", "string"}, {"enum", {"pusher", "stacker"}}};
const json kJointsSchema = {{"type", "array"},
                            {"items", {{"type", "number"}}},
                            {"minItems", 6},
                            {"maxItems", 6},
                            {"description", "six joint angles (rad)"}};
const json kPoseSchema = {
    {"type", "object"},
    {"description",
     "a tool pose: position (m) and roll/pitch/yaw (rad, R = Rz Ry Rx), or a 4x4 matrix (rows)"},
    {"properties",
     {{"position", {{"$ref", "#/components/schemas/Vector3"}}},
      {"rpy", {{"$ref", "#/components/schemas/Vector3"}}},
      {"matrix",
       {{"type", "array"},
        {"minItems", 4},
        {"maxItems", 4},
        {"items",
         {{"type", "array"},
          {"items", {{"type", "number"}}},
          {"minItems", 4},
          {"maxItems", 4}}}}}}}};

}  // namespace

void register_lab_routes(Router& r, GameRuntime& rt) {
  const json e400 = error_response("malformed request (the message names the field)");

  r.post(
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
      [&rt](const httplib::Request& req, httplib::Response& res) {
        json body;
        if (!parse_body(req, res, body)) return;
        const auto arm = read_arm(body, "arm", res);
        if (!arm) return;
        const ArmDef& def = rt.scene().arms[arm_index(*arm)];
        const auto X_WT = read_pose(body, "pose", def.X_WB, res);
        if (!X_WT) return;
        const auto p = rt.published();
        const JointVector q_now = p->snapshot.arms[arm_index(*arm)].joints.q;
        JointVector q_seed = q_now;
        if (body.contains("seed_joints")) {
          const auto s = read_joints(body, "seed_joints", res);
          if (!s) return;
          q_seed = *s;
        }
        const ArmModel& model = rt.model();
        const Eigen::Isometry3d X_FT = model.tool(def.tool).X_FT;
        const Eigen::Isometry3d X_BT = def.X_WB.inverse() * *X_WT;

        // the time shown is the closed form's own (all solutions, each
        // verified by FK); the Jacobian SVD per solution for the table comes after
        const AnalyticIk ik(model);
        const auto t0 = Clock::now();
        AnalyticIkResult sols = ik.solve(X_BT, X_FT);
        const double closed_us =
            std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
        for (IkSolution& sol : sols.solutions)
          sol.sigma_min = min_singular_value(jacobian_space(model, sol.q));

        std::mt19937_64 rng(1);
        const auto t1 = Clock::now();
        const NewtonIkResult nr = ik_newton(model, X_BT, X_FT, q_seed, rng);
        const double newton_us =
            std::chrono::duration<double, std::micro>(Clock::now() - t1).count();
        json newton = {
            {"converged", nr.status == IkStatus::kOk},
            {"status", to_string(nr.status)},
            {"iterations", nr.iterations},
            {"restarts", nr.restarts},
            {"error", nr.status == IkStatus::kOk ? pose_error(X_BT, fk(model, nr.solution.q, X_FT))
                                                 : nr.solution.residual},
            {"microseconds", newton_us},
            {"start", joints_json(q_seed)},
            {"message", nr.message}};
        if (nr.status == IkStatus::kOk) {
          newton["joints"] = joints_json(nr.solution.q);
          newton["singular"] = nr.solution.singular;
        }

        if (sols.status == IkStatus::kInvalidInput)
          return set_error(res, 422, "bad_pose", "pose: " + sols.message);
        if (sols.status == IkStatus::kUnreachable) {
          char words[160];
          std::snprintf(words, sizeof words, "the pose is %.3g mm outside the %s's workspace",
                        1e3 * sols.distance_outside, to_string(*arm));
          json out = {
              {"error",
               {{"code", "unreachable"}, {"message", std::string(words) + ": " + sols.message}}},
              {"distance_outside", sols.distance_outside},
              {"newton", newton},
              {"closed_form_microseconds", closed_us}};
          return set_json(res, 422, out);
        }
        for (IkSolution& s : sols.solutions) s.q = unwrap_near(model, s.q, q_now);
        std::vector<IkSolution> ordered = sols.solutions;
        const auto nearest = nearest_solution(model, ordered, q_now);
        const ArmScene scene = rt.arm_scene(*arm, p->snapshot);
        json rows = json::array();
        for (size_t k = 0; k < sols.solutions.size(); ++k) {
          const IkSolution& s = sols.solutions[k];
          const bool in_limits = model.within_limits(s.q);
          const planners::CollisionReport hit = scene.checker.first_collision(s.q);
          json row = {{"joints", joints_json(s.q)},
                      {"singular", s.singular},
                      {"singularity", s.singularity},
                      {"sigma_min", std::isfinite(s.sigma_min) ? json(s.sigma_min) : json(nullptr)},
                      {"residual", s.residual},
                      {"in_limits", in_limits},
                      {"collision_free", !hit.collision()},
                      {"distance_from_current", (s.q - q_now).norm()}};
          if (hit.collision()) row["collision"] = describe(hit, model, scene.world);
          rows.push_back(row);
        }
        json out = {{"arm", to_string(*arm)},
                    {"target", pose_json(*X_WT)},
                    {"target_base", pose_json(X_BT)},
                    {"current", joints_json(q_now)},
                    {"solutions", rows},
                    {"only_singular", sols.only_singular},
                    {"closed_form_microseconds", closed_us},
                    {"newton", newton},
                    {"snapshot_step", p->snapshot.step}};
        // nearest_solution shifted its copy; find the same row in ours
        out["nearest"] = nullptr;
        if (nearest) {
          for (size_t k = 0; k < sols.solutions.size(); ++k)
            if ((sols.solutions[k].q - ordered[*nearest].q).norm() < 1e-9) out["nearest"] = k;
        }
        set_json(res, 200, out);
      });

  r.post(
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
      [&rt](const httplib::Request& req, httplib::Response& res) {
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
        if (job.execute && rt.published()->busy)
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

  r.get("/api/plans/{id}",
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
        [&rt](const httplib::Request& req, httplib::Response& res) {
          const std::string s = req.matches[1];
          if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789") != std::string::npos)
            return set_error(res, 404, "unknown_plan", "no plan '" + s + "'");
          const auto j = rt.plans().job_json(std::stoull(s));
          if (!j) return set_error(res, 404, "unknown_plan", "no plan " + s);
          set_json(res, 200, *j);
        });

  r.post("/api/lab/jog",
         {{"summary",
           "Move an arm's joints through its servos (a straight joint move, collision-checked)"},
          {"description",
           "{arm, joints: [6]} sets every joint; {arm, joint: 1..6, value} one of them. The "
           "segment from the "
           "arm's configuration is checked against the scene (blocks, table, the other arm) and "
           "refused in "
           "words if it would collide; the simulation checks it again where the arm is when it "
           "applies it."},
          {"requestBody",
           json_body({{"type", "object"},
                      {"required", {"arm"}},
                      {"properties",
                       {{"arm", kArmSchema},
                        {"joints", kJointsSchema},
                        {"joint", {{"type", "integer"}, {"minimum", 1}, {"maximum", 6}}},
                        {"value", {{"type", "number"}, {"description", "rad"}}}}}})},
          {"responses",
           {{"202", json_response("{accepted, arm, from, to}")},
            {"400", e400},
            {"409", error_response("a turn is under way, or the tower is being built")},
            {"422", error_response("out of the joint limits, or the move would collide")}}}},
         [&rt](const httplib::Request& req, httplib::Response& res) {
           json body;
           if (!parse_body(req, res, body)) return;
           const auto arm = read_arm(body, "arm", res);
           if (!arm) return;
           const auto p = rt.published();
           const JointVector q_now = p->snapshot.arms[arm_index(*arm)].joints.q;
           JointVector target = q_now;
           if (body.contains("joints") && body.contains("joint"))
             return set_error(res, 400, "bad_request",
                              "give joints (all six) or joint and value, not both");
           if (body.contains("joints")) {
             const auto q = read_joints(body, "joints", res);
             if (!q) return;
             target = *q;
           } else if (body.contains("joint")) {
             const auto j = read_int(body, "joint", 1, kNumJoints, res);
             if (!j) return;
             if (!body.contains("value") || !body["value"].is_number() ||
                 !std::isfinite(body["value"].get<double>()))
               return set_error(res, 400, "bad_request", "value: expected a finite number (rad)");
             target[*j - 1] = body["value"].get<double>();
           } else {
             return set_error(res, 400, "bad_request",
                              "missing field: joints ([6]) or joint (1..6) and value");
           }
           if (!check_limits(rt.model(), target, "joints", res)) return;
           if (p->busy)
             return set_error(res, 409, "busy",
                              "a turn is under way; the arms are the game's until it ends");
           const ArmScene scene = rt.arm_scene(*arm, p->snapshot);
           if (const auto hit = scene.segment_collision(q_now, target))
             return set_error(res, 422, "collision",
                              std::string("the ") + to_string(*arm) + " would collide: " + *hit);
           rt.jog(*arm, target);
           set_json(res, 202,
                    {{"accepted", true},
                     {"arm", to_string(*arm)},
                     {"from", joints_json(q_now)},
                     {"to", joints_json(target)}});
         });

  r.post(
      "/api/lab/overlays",
      {{"summary",
        "What lab mode draws over the picture: collision spheres, screw axes, ghosts, the plan's "
        "trace"},
       {"description",
        "Every field is optional and replaces its part of the state: spheres and screw_axes as "
        "true/false for "
        "both arms or {pusher, stacker}; ghosts a list of {arm, joints} drawn as translucent arms "
        "(IK "
        "previews); trace true (the latest plan), false, or a plan id."},
       {"requestBody",
        json_body({{"type", "object"},
                   {"properties",
                    {{"spheres", {{"description", "bool or {pusher: bool, stacker: bool}"}}},
                     {"screw_axes", {{"description", "bool or {pusher: bool, stacker: bool}"}}},
                     {"ghosts",
                      {{"type", "array"},
                       {"maxItems", kMaxGhosts},
                       {"items",
                        {{"type", "object"},
                         {"required", {"arm", "joints"}},
                         {"properties", {{"arm", kArmSchema}, {"joints", kJointsSchema}}}}}}},
                     {"trace", {{"description", "true, false or a plan id"}}}}}})},
       {"responses",
        {{"200", json_response("the overlay state")},
         {"400", e400},
         {"404", error_response("trace: no such plan")},
         {"422", error_response("a ghost's joints out of the limits")}}}},
      [&rt](const httplib::Request& req, httplib::Response& res) {
        json body;
        if (!parse_body(req, res, body)) return;
        LabOverlays o = rt.overlays();
        for (const auto& [key, value] : body.items())
          if (key != "spheres" && key != "screw_axes" && key != "ghosts" && key != "trace")
            return set_error(res, 400, "bad_request",
                             key + ": unknown field (spheres, screw_axes, ghosts, trace)");
        if (body.contains("spheres") && !read_arm_flags(body, "spheres", o.spheres, res)) return;
        if (body.contains("screw_axes") && !read_arm_flags(body, "screw_axes", o.screw_axes, res))
          return;
        if (body.contains("ghosts")) {
          const json& g = body["ghosts"];
          if (!g.is_array())
            return set_error(res, 400, "bad_request", "ghosts: expected a list of {arm, joints}");
          if (g.size() > kMaxGhosts)
            return set_error(res, 400, "bad_request",
                             "ghosts: at most " + std::to_string(kMaxGhosts));
          o.ghosts.clear();
          for (size_t i = 0; i < g.size(); ++i) {
            const std::string f = "ghosts[" + std::to_string(i) + "]";
            if (!g[i].is_object())
              return set_error(res, 400, "bad_request", f + ": expected {arm, joints}");
            const auto a = read_arm(g[i], "arm", res, f + ".arm");
            if (!a) return;
            const auto q = read_joints(g[i], "joints", res, f + ".joints");
            if (!q) return;
            if (!check_limits(rt.model(), *q, f + ".joints", res)) return;
            o.ghosts.push_back({*a, *q});
          }
        }
        if (body.contains("trace")) {
          const json& t = body["trace"];
          if (t.is_boolean()) {
            o.trace = t.get<bool>();
            o.trace_plan = 0;
          } else if (t.is_number_unsigned() || t.is_number_integer()) {
            const long long id = t.get<long long>();
            if (id <= 0 || !rt.plans().job_json(static_cast<uint64_t>(id)))
              return set_error(res, 404, "unknown_plan", "trace: no plan " + t.dump());
            o.trace = true;
            o.trace_plan = static_cast<uint64_t>(id);
          } else {
            return set_error(res, 400, "bad_request", "trace: expected true, false or a plan id");
          }
        }
        rt.set_overlays(o);
        set_json(res, 200, overlays_json(o, rt.latest_plan()));
      });

  r.get(
      "/api/lab/pick",
      {{"summary", "The point under a pixel of the live stream: on a block, or on the table"},
       {"description",
        "For choosing a target in the picture: the first block the pixel's ray enters (its id, the "
        "point "
        "and the face's outward normal), else the table top's point; null when the ray misses "
        "both."},
       {"parameters",
        {query_param("x", "pixel column", {{"type", "number"}}, true),
         query_param("y", "pixel row", {{"type", "number"}}, true)}},
       {"responses",
        {{"200", json_response("{on: block|table|null, block, point, normal}")}, {"400", e400}}}},
      [&rt](const httplib::Request& req, httplib::Response& res) {
        const auto x = read_query_number(req, "x", 0, rt.options().stream_width, res);
        if (!x) return;
        const auto y = read_query_number(req, "y", 0, rt.options().stream_height, res);
        if (!y) return;
        auto vec = [](const Eigen::Vector3d& v) { return json{v.x(), v.y(), v.z()}; };
        if (const auto hit = rt.pick(*x, *y))
          return set_json(res, 200,
                          {{"on", "block"},
                           {"block", hit->id},
                           {"point", vec(hit->point_W)},
                           {"normal", vec(hit->normal_W)}});
        const Ray ray = rt.stream_camera().pixel_to_ray(*x, *y);
        const double z = rt.scene().table_top_z;
        const Eigen::Vector3d half = 0.5 * rt.scene().table_size;
        if (std::abs(ray.direction_W.z()) > 1e-9) {
          const double t = (z - ray.origin_W.z()) / ray.direction_W.z();
          const Eigen::Vector3d p = ray.origin_W + t * ray.direction_W;
          if (t > 0 && std::abs(p.x()) <= half.x() && std::abs(p.y()) <= half.y())
            return set_json(res, 200, {{"on", "table"}, {"point", vec(p)}, {"normal", {0, 0, 1}}});
        }
        set_json(res, 200, {{"on", nullptr}});
      });

  r.get("/api/lab",
        {{"summary",
          "Lab mode's overlay state, the latest plan, and each arm's joints and tool pose"},
         {"responses", {{"200", json_response("overlays, latest_plan, arms")}}}},
        [&rt](const httplib::Request&, httplib::Response& res) {
          const auto p = rt.published();
          json out = overlays_json(rt.overlays(), rt.latest_plan());
          json arms = json::array();
          for (int a = 0; a < kNumArms; ++a) {
            const ArmSnapshot& s = p->snapshot.arms[a];
            const ArmDef& def = rt.scene().arms[a];
            json limits = json::array();
            for (const JointLimits& l : rt.model().limits) limits.push_back({l.lower, l.upper});
            arms.push_back(
                {{"name", s.name},
                 {"joints", joints_json(s.joints.q)},
                 {"home", joints_json(def.q_home)},
                 {"limits", limits},
                 {"tool_pose", pose_json(s.X_WT)},
                 {"tool_pose_fk", pose_json(def.X_WB * fk(rt.model(), s.joints.q,
                                                          rt.model().tool(def.tool).X_FT))}});
          }
          out["arms"] = arms;
          out["moving"] = p->moving;
          out["busy"] = p->busy;
          set_json(res, 200, out);
        });
}

}  // namespace jenga::web
