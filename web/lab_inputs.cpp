#include "web/lab_inputs.h"

#include <cmath>

#include "robots/ik.h"
#include "robots/lie.h"
#include "web/api.h"
// after Eigen: glibc's resolv.h (through httplib) defines _res, a name Eigen uses
#include <httplib.h>

namespace jenga::web {

using nlohmann::json;

// the arm named by body[key]; errors name `label` (default: key)
std::optional<ArmId> read_arm(const json& body, const std::string& key, httplib::Response& res,
                              std::string label) {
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
                                       httplib::Response& res, std::string label) {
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

}  // namespace jenga::web
