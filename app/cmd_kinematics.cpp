// jenga fk / jenga ik: the arm's kinematics from the command line.
#include <cmath>
#include <iostream>
#include <memory>
#include <random>

#include "app/command.h"
#include "app/json_util.h"
#include "web/codec.h"
#include "robots/ik.h"
#include "robots/kinematics.h"
#include "robots/lie.h"
#include "robots/model_io.h"

namespace jenga::app {

namespace {

JointVector joints_from(const std::vector<double>& v, const char* what) {
  if (v.size() != kNumJoints)
    throw BadInput(std::string(what) + ": expected 6 joint angles, got " + std::to_string(v.size()));
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) {
    if (!std::isfinite(v[i])) throw BadInput(std::string(what) + ": joint " + std::to_string(i + 1) + " is not finite");
    q[i] = v[i];
  }
  return q;
}

const ToolDef& tool_from(const ArmModel& model, const std::string& name) {
  try {
    return model.tool(name);
  } catch (const std::invalid_argument& e) {
    throw BadInput(std::string("--tool: ") + e.what());
  }
}

struct FkArgs {
  std::vector<double> q;
  std::string tool = "seed";
};

std::function<int()> setup_fk(CLI::App& cmd) {
  auto args = std::make_shared<FkArgs>();
  cmd.add_option("q", args->q, "six joint angles (rad)")->required()->expected(6);
  cmd.add_option("--tool", args->tool, "tool frame: seed (the report's M), flange, stick, suction")
      ->capture_default_str();
  return [args] {
    const ArmModel& model = default_arm_model();
    const JointVector q = joints_from(args->q, "q");
    const ToolDef& tool = tool_from(model, args->tool);
    const LinkPoses links = fk_links(model, q);
    nlohmann::json out;
    out["frame"] = "base";
    out["tool"] = tool.name;
    out["q"] = to_json_vector(q);
    out["X_WT"] = to_json(links.X_BF * tool.X_FT);
    out["tool_pose"] = web::pose_json(links.X_BF * tool.X_FT);
    out["X_WF"] = to_json(links.X_BF);
    nlohmann::json link_frames = nlohmann::json::array();
    for (int i = 0; i <= kNumJoints; ++i)
      link_frames.push_back({{"name", model.links[i].name}, {"X_WL", to_json(links.X_BL[i])}});
    out["links"] = link_frames;
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  };
}

struct IkArgs {
  std::vector<double> pose;
  std::vector<double> near;
  std::string method = "analytic";
  std::string tool = "seed";
  uint64_t seed = 1;
};

std::function<int()> setup_ik(CLI::App& cmd) {
  auto args = std::make_shared<IkArgs>();
  cmd.add_option("pose", args->pose, "X Y Z ROLL PITCH YAW (m, rad; R = Rz(yaw) Ry(pitch) Rx(roll))")
      ->required()
      ->expected(6);
  cmd.add_option("--near", args->near, "choose the solution nearest this configuration (6 rad)")
      ->expected(6);
  cmd.add_option("--method", args->method, "analytic (all solutions) or newton (the seed's)")
      ->check(CLI::IsMember({"analytic", "newton"}))
      ->capture_default_str();
  cmd.add_option("--tool", args->tool, "tool frame: seed, flange, stick, suction")->capture_default_str();
  cmd.add_option("--seed", args->seed, "random seed of newton's restarts")->capture_default_str();
  return [args] {
    const ArmModel& model = default_arm_model();
    for (double v : args->pose)
      if (!std::isfinite(v)) throw BadInput("pose: every value must be finite");
    const Eigen::Isometry3d X_BT = make_pose({args->pose[0], args->pose[1], args->pose[2]},
                                             {args->pose[3], args->pose[4], args->pose[5]});
    const JointVector q_near = args->near.empty() ? JointVector::Zero() : joints_from(args->near, "--near");
    const ToolDef& tool = tool_from(model, args->tool);
    nlohmann::json out;
    out["method"] = args->method;
    out["tool"] = tool.name;
    out["target"] = to_json(X_BT);
    std::vector<IkSolution> solutions;
    if (args->method == "analytic") {
      const AnalyticIkResult r = AnalyticIk(model).solve(X_BT, tool.X_FT);
      out["status"] = to_string(r.status);
      if (r.status == IkStatus::kUnreachable) out["distance_outside"] = r.distance_outside;
      out["only_singular"] = r.only_singular;
      if (!r.message.empty()) out["message"] = r.message;
      solutions = r.solutions;
    } else {
      std::mt19937_64 rng(args->seed);
      const NewtonIkResult r = ik_newton(model, X_BT, tool.X_FT, q_near, rng);
      out["status"] = to_string(r.status);
      out["iterations"] = r.iterations;
      out["restarts"] = r.restarts;
      if (!r.message.empty()) out["message"] = r.message;
      if (r.status == IkStatus::kOk) solutions.push_back(r.solution);
    }
    const auto chosen = nearest_solution(model, solutions, q_near);
    nlohmann::json sols = nlohmann::json::array(), singular = nlohmann::json::array();
    for (const IkSolution& s : solutions) {
      sols.push_back(to_json_vector(s.q));
      singular.push_back(s.singular);
    }
    out["solutions"] = sols;
    out["singular"] = singular;
    if (chosen) {
      out["chosen"] = to_json_vector(solutions[*chosen].q);
      out["chosen_index"] = *chosen;
      out["residual"] = pose_error(X_BT, fk(model, solutions[*chosen].q, tool.X_FT));
    }
    std::cout << out.dump(2) << "\n";
    return chosen ? kExitOk : kExitUnreachable;
  };
}

const bool kFk = register_command({"fk", "forward kinematics: tool pose and every link frame", 10, setup_fk});
const bool kIk = register_command({"ik", "inverse kinematics: all solutions and the chosen one", 11, setup_ik});

}  // namespace

}  // namespace jenga::app
