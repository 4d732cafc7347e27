#include "game/session_codec.h"

namespace jenga::game {

nlohmann::json turn_result_json(const TurnResult& r) {
  nlohmann::json j = {{"block", r.block},
                      {"from", {{"level", r.from.level}, {"slot", r.from.slot}}},
                      {"outcome", to_string(r.outcome)},
                      {"reason", r.reason},
                      {"start_time", r.start_time},
                      {"end_time", r.end_time},
                      {"sim_seconds", r.end_time - r.start_time},
                      {"peak_push_force", r.peak_push_force},
                      {"push_distance", r.push_distance}};
  if (r.to) j["to"] = {{"level", r.to->level}, {"slot", r.to->slot}};
  if (!r.failure.empty()) j["failure"] = r.failure;
  nlohmann::json phases = nlohmann::json::array();
  for (const auto& [phase, start] : r.phases)
    phases.push_back({{"phase", to_string(phase)}, {"arm", jenga::to_string(phase_arm(phase))}, {"start", start}});
  j["phases"] = phases;
  if (r.placed)
    j["placed"] = {{"lateral", r.placed->lateral}, {"vertical", r.placed->vertical}, {"yaw", r.placed->yaw}};
  if (!r.watch.empty()) {
    nlohmann::json watch = nlohmann::json::array();
    for (const PhaseWatch& w : r.watch)
      watch.push_back({{"phase", to_string(w.phase)}, {"block", w.worst.block}, {"moved", w.worst.moved},
                       {"tilt", w.worst.tilt}});
    j["watch"] = watch;
  }
  if (!r.touches.empty()) {
    nlohmann::json touches = nlohmann::json::array();
    for (const ArmTouch& t : r.touches)
      touches.push_back({{"phase", to_string(t.phase)}, {"arm", jenga::to_string(t.arm)}, {"link", t.link},
                         {"block", t.block}, {"time", t.time}});
    j["touches"] = touches;
  }
  return j;
}

nlohmann::json build_result_json(const BuildProgress& p) {
  nlohmann::json j = {{"build", true}, {"ok", p.ok}, {"placed", p.placed}, {"total", p.total},
                      {"reason", p.reason}, {"sim_seconds", p.end_time - p.start_time}};
  if (!p.failure.empty()) j["failure"] = p.failure;
  return j;
}

nlohmann::json tower_def_json(const TowerDef& t) {
  return {{"levels", t.levels},
          {"length", t.length},
          {"width", t.width},
          {"height", t.height},
          {"mass", t.mass},
          {"height_tolerance", t.height_tolerance},
          {"width_tolerance", t.width_tolerance},
          {"lateral_gap", t.lateral_gap},
          {"seed", t.seed}};
}

nlohmann::json select_command_json(uint32_t block, const std::string& source) {
  return {{"op", "select"}, {"block", block}, {"source", source}};
}

nlohmann::json move_arm_command_json(ArmId arm, const std::vector<JointVector>& waypoints, const std::string& source) {
  nlohmann::json wps = nlohmann::json::array();
  for (const JointVector& q : waypoints) wps.push_back(std::vector<double>(q.data(), q.data() + kNumJoints));
  return {{"op", "move_arm"}, {"arm", jenga::to_string(arm)}, {"waypoints", wps}, {"source", source}};
}

}  // namespace jenga::game
