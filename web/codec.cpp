#include "web/codec.h"

#include "game/session.h"
#include "game/session_codec.h"
#include "robots/lie.h"

namespace jenga::web {

using nlohmann::json;

namespace {

// the latest turns in the state, oldest first, so a page opened mid-game can draw its log
constexpr size_t kHistoryInState = 50;

json turn_view_json(const game::TurnView& t) {
  return {{"block", t.block}, {"phase", t.phase ? game::to_string(*t.phase) : "queued"}, {"elapsed", t.elapsed}};
}

json block_json(const BlockState& b, const game::BlockView* v) {
  json j = {{"id", b.id.index}, {"pose", pose_json(b.X_WB)}, {"size", vec_json(b.size)}, {"awake", b.awake}};
  j["level"] = v && v->slot ? json(v->slot->level) : json(nullptr);
  j["slot"] = v && v->slot ? json(v->slot->slot) : json(nullptr);
  j["legal"] = v && !v->refusal;
  if (v && v->refusal) {
    j["why_not"] = v->refusal->message;
    j["why_not_code"] = v->refusal->code;
  }
  j["tight"] = v && v->tight;
  j["risky"] = v && v->risky;
  return j;
}

json arm_json(const ArmSnapshot& a, const game::ArmActivity& act) {
  json q = json::array(), qd = json::array(), tau = json::array();
  for (int i = 0; i < kNumJoints; ++i) {
    q.push_back(a.joints.q[i]);
    qd.push_back(a.joints.qd[i]);
    tau.push_back(a.joints.tau[i]);
  }
  json j = {{"name", a.name}, {"tool", a.tool}, {"joints", q}, {"joint_velocities", qd},
            {"joint_torques", tau}, {"tool_pose", pose_json(a.X_WT)}, {"phase", act.phase},
            {"force", act.force}, {"suction", a.suction_on}};
  j["held"] = a.held ? json(a.held->index) : json(nullptr);
  return j;
}

json build_json(const game::BuildProgress& p, double now) {
  json j = {{"placed", p.placed}, {"total", p.total}, {"detected", p.detected}, {"looks", p.looks},
            {"phase", p.phase},   {"done", p.done},   {"ok", p.ok},             {"reason", p.reason},
            {"sim_seconds", (p.done ? p.end_time : now) - p.start_time}};
  if (!p.failure.empty()) j["failure"] = p.failure;
  return j;
}

}  // namespace

json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

json joints_json(const JointVector& q) { return std::vector<double>(q.data(), q.data() + kNumJoints); }

json pose_json(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  json m = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c) row.push_back(X.matrix()(r, c));
    m.push_back(row);
  }
  return {{"position", vec_json(X.translation())},
          {"quaternion", {q.w(), q.x(), q.y(), q.z()}},
          {"rpy", vec_json(matrix_to_rpy(X.linear()))},
          {"matrix", m}};
}

json turn_json(const game::TurnResult& r) { return game::turn_result_json(r); }

json state_json(const game::GameSnapshot& g, const WorldSnapshot& snap) {
  json blocks = json::array();
  for (const BlockState& b : snap.blocks) blocks.push_back(block_json(b, g.block(b.id.index)));
  json arms = json::array();
  for (int a = 0; a < kNumArms; ++a) arms.push_back(arm_json(snap.arms[a], g.arms[a]));
  json scores = json::array();
  for (int p = 0; p < g.players; ++p) scores.push_back(g.score[p]);
  json j = {{"mode", game::to_string(g.mode)},
            {"levels", g.levels},
            {"seed", g.seed},
            {"tower", blocks},
            {"arms", arms},
            {"turn", g.turn ? turn_view_json(*g.turn) : json(nullptr)},
            {"next", g.next ? turn_view_json(*g.next) : json(nullptr)},
            {"can_queue", g.can_queue},
            {"turns", g.turns()},
            {"score", scores},
            {"players", g.players},
            {"current_player", g.current_player},
            {"over", g.over},
            {"top_level", g.top_level},
            {"highest_complete_level", g.highest_complete_level},
            {"sim_time", snap.time},
            {"step", snap.step},
            {"state_hash", game::hash_to_hex(snap.state_hash)}};
  j["loser"] = g.loser ? json(*g.loser) : json(nullptr);
  j["over_reason"] = g.over_reason.empty() ? json(nullptr) : json(g.over_reason);
  if (g.build) j["build"] = build_json(*g.build, snap.time);
  j["last_outcome"] = g.last_outcome() ? turn_json(*g.last_outcome()) : json(nullptr);
  json recent = json::array();
  const size_t n = g.turns();
  for (size_t i = n > kHistoryInState ? n - kHistoryInState : 0; i < n; ++i) recent.push_back(turn_json((*g.history)[i]));
  j["history"] = recent;
  return j;
}

int refusal_status(const std::string& code) {
  if (code == "internal") return 500;
  if (code == "unknown_block") return 404;
  if (code == "busy" || code == "tower_fallen" || code == "game_over" || code == "build_failed") return 409;
  return 422;
}

nlohmann::json hint_json(const game::Hint& h) {
  return {{"block", h.block},
          {"level", h.level},
          {"slot", h.slot},
          {"prediction", game::to_string(h.prediction)},
          {"peak_force", h.peak_force},
          {"moved", h.moved},
          {"tilt", h.tilt},
          {"moved_block", h.moved_block},
          {"sim_seconds", h.sim_seconds},
          {"reason", h.reason}};
}

}  // namespace jenga::web
