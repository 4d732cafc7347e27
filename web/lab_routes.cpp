// Lab mode's REST (issue 9): jog an arm, the overlays drawn over the
// picture, the point under a pixel, and the lab state. Handlers parse,
// validate, read the published snapshot, or enqueue: jogs go to the sim
// thread. The IK and planning endpoints are in ik_routes.cpp and
// plan_routes.cpp, registered from here.
#include "web/lab_routes.h"

#include <cmath>

#include "robots/kinematics.h"
#include "web/api.h"
#include "web/game_routes.h"
#include "web/lab_inputs.h"
#include "web/plan_jobs.h"
// after Eigen: glibc's resolv.h (through httplib) defines _res, a name Eigen uses
#include <httplib.h>

namespace jenga::web {

namespace {

using nlohmann::json;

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

}  // namespace

void register_lab_routes(Router& r) {
  // in the order they always were: /api/ik, /api/plan and /api/plans/{id}, then lab's own
  register_ik_routes(r);
  register_plan_routes(r);

  const json e400 = error_response("malformed request (the message names the field)");

  r.room_post("/api/lab/jog",
         {{"summary",
           "Move an arm's joints through its servos (a straight joint move, collision-checked)"},
          {"description",
           "{arm, joints: [6]} sets every joint; {arm, joint: 1..6, value} one of them. The "
           "simulation decides at its next step: the segment from where the arm is then is "
           "checked against the scene (blocks, table, the other arm) and refused in words if it "
           "would collide; 202 means the arm is moving."},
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
            {"422", error_response("out of the joint limits, or the move would collide")},
            {"503", error_response("the simulation did not take the command in time (nothing changed)")}}}},
         [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        GameRuntime& rt = *room;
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
           // the sim thread decides, from where the arm is when it takes the command
           const auto answer = rt.jog(*arm, target);
           if (!answer) return set_not_taken(res);
           if (answer->refusal) return set_refusal(res, *answer->refusal);
           set_json(res, 202,
                    {{"accepted", true},
                     {"arm", to_string(*arm)},
                     {"from", joints_json(answer->from.value_or(q_now))},
                     {"to", joints_json(target)}});
         });

  r.room_post(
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
      [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        GameRuntime& rt = *room;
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

  r.room_get(
      "/api/lab/pick",
      {{"summary", "The point under a pixel of the live stream: on a block, or on the table"},
       {"description",
        "For choosing a target in the picture: the first block the pixel's ray enters (its id, the "
        "point "
        "and the face's outward normal), else the table top's point; null when the ray misses "
        "both."},
       {"parameters",
        {query_param("x", "pixel column", {{"type", "number"}}, true),
         query_param("y", "pixel row", {{"type", "number"}}, true),
         query_param("viewer", "the viewer whose picture it is (its camera and size)", {{"type", "string"}}),
         query_param("width", "of the viewer's picture (with height; default: its stream's size now)", {{"type", "integer"}}),
         query_param("height", "of the viewer's picture", {{"type", "integer"}})}},
       {"responses",
        {{"200", json_response("{on: block|table|null, block, point, normal}")},
         {"400", e400},
         {"404", error_response("no such viewer (unknown_viewer), or no such room")}}}},
      [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        GameRuntime& rt = *room;
        const std::string viewer = req.has_param("viewer") ? req.get_param_value("viewer") : "";
        if (!viewer.empty() && !rt.viewers().contains(viewer))
          return set_error(res, 404, "unknown_viewer", "no viewer '" + viewer + "' in this room");
        // the size of the picture clicked, while a resized stream re-opens
        std::optional<StreamSize> shown;
        if (!read_shown_size_query(req, shown, res)) return;
        const Camera cam = shown ? rt.viewer_camera(viewer, *shown) : rt.viewer_camera(viewer);
        const auto x = read_query_number(req, "x", 0, cam.width, res);
        if (!x) return;
        const auto y = read_query_number(req, "y", 0, cam.height, res);
        if (!y) return;
        auto vec = [](const Eigen::Vector3d& v) { return json{v.x(), v.y(), v.z()}; };
        if (const auto hit = pick_block(cam, *x, *y, rt.published()->boxes))
          return set_json(res, 200,
                          {{"on", "block"},
                           {"block", hit->id},
                           {"point", vec(hit->point_W)},
                           {"normal", vec(hit->normal_W)}});
        const Ray ray = cam.pixel_to_ray(*x, *y);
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

  r.room_get("/api/lab",
        {{"summary",
          "Lab mode's overlay state, the latest plan, and each arm's joints and tool pose"},
         {"responses", {{"200", json_response("overlays, latest_plan, arms")}}}},
        [](const std::shared_ptr<GameRuntime>& room, const httplib::Request&, httplib::Response& res) {
        GameRuntime& rt = *room;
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
          out["moving"] = p->game.lab_moving[0] || p->game.lab_moving[1];
          out["busy"] = p->game.busy();
          set_json(res, 200, out);
        });
}

}  // namespace jenga::web
