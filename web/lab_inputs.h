// The request readers and schemas lab mode's routes share (web/lab_routes.cpp,
// ik_routes.cpp, plan_routes.cpp): each reader checks one field at the
// boundary and, when it is wrong, answers 400/422 naming it and returns
// nullopt or false.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/physics/world_types.h"
#include "robots/arm_model.h"

namespace httplib {
struct Response;
}

namespace jenga::web {

// the arm named by body[key]; errors name `label` (default: key)
std::optional<ArmId> read_arm(const nlohmann::json& body, const std::string& key,
                              httplib::Response& res, std::string label = "");
// `n` finite numbers
std::optional<std::vector<double>> read_numbers(const nlohmann::json& v, const std::string& field,
                                                size_t n, httplib::Response& res);
// six joint angles body[field]; errors name `label` (default: field)
std::optional<JointVector> read_joints(const nlohmann::json& body, const std::string& field,
                                       httplib::Response& res, std::string label = "");
// 422 naming the joint when q is outside the model's limits
bool check_limits(const ArmModel& model, const JointVector& q, const std::string& field,
                  httplib::Response& res);
// a pose {position, rpy} or {matrix: 4x4 rows}, in the world (default) or the
// arm's base frame ("frame": "base"); returned in the world
std::optional<Eigen::Isometry3d> read_pose(const nlohmann::json& body, const std::string& field,
                                           const Eigen::Isometry3d& X_WB, httplib::Response& res);

// OpenAPI schemas of an arm name, six joints and a tool pose
extern const nlohmann::json kArmSchema;
extern const nlohmann::json kJointsSchema;
extern const nlohmann::json kPoseSchema;

}  // namespace jenga::web
