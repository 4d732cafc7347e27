#include "engine/physics/sim_script.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "engine/physics/scene_def.h"
#include "robots/json_reader.h"

namespace jenga {

// errors name the file and the field (robots/json_reader.h)
using SceneReader = JsonReader<SceneError>;

SimScript parse_sim_script(const std::string& text, const std::string& source,
                           const ArmModel& model) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw SceneError(source + ": not valid JSON: " + e.what());
  }
  const SceneReader root(doc, source, "");
  SimScript s;
  for (size_t i = 0; i < root.array_size(); ++i) {
    const SceneReader c = root.at(i);
    ScriptCommand cmd;
    cmd.t = c.at("t").non_negative();
    const std::string arm = c.at("arm").string();
    if (arm == "pusher")
      cmd.arm = ArmId::kPusher;
    else if (arm == "stacker")
      cmd.arm = ArmId::kStacker;
    else
      c.at("arm").fail("unknown arm '" + arm + "' (pusher, stacker)");
    if (c.has("q")) {
      const Eigen::VectorXd q = c.at("q").vector(kNumJoints);
      for (int j = 0; j < kNumJoints; ++j)
        if (q[j] < model.limits[static_cast<size_t>(j)].lower ||
            q[j] > model.limits[static_cast<size_t>(j)].upper)
          c.at("q").at(static_cast<size_t>(j)).fail("outside the joint limits");
      cmd.q = JointVector(q);
      if (c.has("duration")) cmd.duration = c.at("duration").non_negative();
    }
    if (c.has("suction")) cmd.suction = c.at("suction").boolean();
    if (!cmd.q && !cmd.suction) c.fail("expected \"q\" or \"suction\"");
    s.commands.push_back(cmd);
  }
  std::stable_sort(s.commands.begin(), s.commands.end(),
                   [](const ScriptCommand& a, const ScriptCommand& b) { return a.t < b.t; });
  return s;
}

SimScript load_sim_script(const std::string& path, const ArmModel& model) {
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_sim_script(ss.str(), path, model);
}

void ScriptPlayer::apply(World& world) {
  const double now = world.time();
  // a command is due once the step starting now reaches its time (half a step
  // of slack so that t = k dt lands on step k despite rounding)
  while (next_ < script_.commands.size() && script_.commands[next_].t <= now + 0.5 * world.dt()) {
    const ScriptCommand& c = script_.commands[next_++];
    if (c.suction) world.set_suction(c.arm, *c.suction);
    if (c.q) {
      Move& m = moves_[static_cast<size_t>(arm_index(c.arm))];
      m.from = world.joint_state(c.arm).q_ref;
      m.to = *c.q;
      m.t0 = now;
      m.duration = c.duration;
      m.active = true;
    }
  }
  for (int a = 0; a < kNumArms; ++a) {
    Move& m = moves_[static_cast<size_t>(a)];
    if (!m.active) continue;
    const ArmId arm = static_cast<ArmId>(a);
    // the reference now, and its mean rate over the coming step: a servo that
    // is on the reference then lands on it at the end of the step
    auto ref = [&m](double t) -> JointVector {
      if (m.duration <= 0.0 || t >= m.duration) return m.to;
      const double s = t / m.duration;
      return m.from + s * s * (3.0 - 2.0 * s) * (m.to - m.from);  // smoothstep
    };
    const double t = now - m.t0;
    const JointVector q0 = ref(t), q1 = ref(t + world.dt());
    world.command_arm(arm, q0, (q1 - q0) / world.dt());
    if (m.duration <= 0.0 || t >= m.duration) {
      world.command_arm(arm, m.to, JointVector::Zero());
      m.active = false;
    }
  }
}

bool ScriptPlayer::done() const {
  if (next_ < script_.commands.size()) return false;
  for (const Move& m : moves_)
    if (m.active) return false;
  return true;
}

}  // namespace jenga
