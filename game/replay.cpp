#include "game/replay.h"

#include <utility>

#include "game/session_codec.h"

namespace jenga::game {

namespace {
// TurnDef switches added after sessions were recorded, on by default
constexpr std::pair<const char*, bool TurnDef::*> kSwitchedOnLater[] = {
    {"refuse_tipping", &TurnDef::refuse_tipping},              // blocks that would tip were pushed
    {"settle_after_backoff", &TurnDef::settle_after_backoff},  // a backed-off push ended unsettled
    {"limit_room", &TurnDef::limit_room},                      // plans ran up to the joint limits
    {"carry_start_checked", &TurnDef::carry_start_checked},    // a carry's start had a line's margin
    {"astray_is_risky", &TurnDef::astray_is_risky},            // a block the push turned ended failed
    {"backoff_recovers", &TurnDef::backoff_recovers},          // a back-off that started against a block failed
    {"place_check_margin", &TurnDef::place_check_margin},      // rolls placeable by a hair were taken
    {"pull_can_shorten", &TurnDef::pull_can_shorten},          // a pull that jumped at its end failed
    {"take_checks_carry", &TurnDef::take_checks_carry},        // a take whose carry met the top level was started
};
}  // namespace

GameOptions options_from_header(const SessionHeader& h) {
  GameOptions o;
  o.seed = h.seed;
  o.hash_every = h.hash_every;
  const auto mode = mode_from_string(h.mode);
  if (!mode) throw SessionError(SessionError::Kind::kCorrupt, "header: unknown mode '" + h.mode + "'");
  o.mode = *mode;
  if (!h.tower.contains("levels") || !h.tower["levels"].is_number_integer())
    throw SessionError(SessionError::Kind::kCorrupt, "header: tower.levels: expected an integer");
  o.levels = h.tower["levels"].get<int>();
  if (h.extra.is_object() && h.extra.contains("turn")) {
    try {
      o.turn = h.extra["turn"].get<TurnDef>();
      // recorded before the field: the first tries got a tenth of the budget
      if (!h.extra["turn"].contains("plan_first_iterations")) o.turn.plan_first_iterations = o.turn.plan_iterations / 10;
      // the behaviours switched on after sessions were first recorded: a
      // header without the field was played with it off
      for (const auto& [field, on] : kSwitchedOnLater)
        if (!h.extra["turn"].contains(field)) o.turn.*on = false;
    } catch (const nlohmann::json::exception& e) {
      throw SessionError(SessionError::Kind::kCorrupt, std::string("header: extra.turn: ") + e.what());
    }
  }
  if (o.mode == Mode::kAutoplay && h.extra.is_object() && h.extra.contains("autoplay")) {
    const nlohmann::json& a = h.extra["autoplay"];
    if (!a.is_string() || (a != "lookahead" && a != "honest"))
      throw SessionError(SessionError::Kind::kCorrupt, "header: extra.autoplay: expected \"honest\" or \"lookahead\"");
    o.lookahead = a == "lookahead";
  }
  if (o.mode == Mode::kBuild) {
    const nlohmann::json b = h.extra.is_object() ? h.extra.value("build", nlohmann::json()) : nlohmann::json();
    if (!b.is_object() || !b.contains("blocks") || !b["blocks"].is_number_integer())
      throw SessionError(SessionError::Kind::kCorrupt, "header: extra.build.blocks: expected an integer");
    o.build.blocks = b["blocks"].get<int>();
    if (o.build.blocks != 24 && o.build.blocks != 54)
      throw SessionError(SessionError::Kind::kCorrupt, "header: extra.build.blocks: must be 24 or 54");
    // a switch of the build: absent is off (pick_for_carry: off before it was recorded)
    const auto flag = [&](const char* field) {
      if (!b.contains(field)) return false;
      if (!b[field].is_boolean())
        throw SessionError(SessionError::Kind::kCorrupt, std::string("header: extra.build.") + field + ": expected true or false");
      return b[field].get<bool>();
    };
    o.autoplay_after_build = flag("autoplay");
    o.build.pick_for_carry = flag("pick_for_carry");
  }
  return o;
}

namespace {

// {"arm": "pusher"|"stacker", "waypoints": [[6 numbers], ...]} of a move_arm command
std::optional<std::pair<ArmId, std::vector<JointVector>>> move_from_json(const nlohmann::json& body,
                                                                        std::string& why) {
  const std::string arm = body.contains("arm") && body["arm"].is_string() ? body["arm"].get<std::string>() : "";
  if (arm != "pusher" && arm != "stacker") {
    why = "arm: expected pusher or stacker";
    return std::nullopt;
  }
  if (!body.contains("waypoints") || !body["waypoints"].is_array()) {
    why = "waypoints: expected an array";
    return std::nullopt;
  }
  std::vector<JointVector> wps;
  for (const auto& w : body["waypoints"]) {
    if (!w.is_array() || w.size() != kNumJoints) {
      why = "waypoints: each one six numbers";
      return std::nullopt;
    }
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) {
      if (!w[i].is_number()) {
        why = "waypoints: each one six numbers";
        return std::nullopt;
      }
      q[i] = w[i].get<double>();
    }
    wps.push_back(q);
  }
  return std::make_pair(arm == "pusher" ? ArmId::kPusher : ArmId::kStacker, wps);
}

}  // namespace

std::string divergence_message(const Session& session, uint64_t step) {
  const std::string recorded = session.header.build.empty() ? "an unknown build" : session.header.build;
  const std::string here = build_identity();
  std::string m = "recorded by " + recorded + "; this build" + (recorded == here ? "" : " (" + here + ")") +
                  "'s physics diverges at step " + std::to_string(step);
  if (session.has_motion())
    m += "; the recorded motion is still viewable and exportable";
  else
    m += "; this session (format " + std::to_string(session.header.format) +
         ") holds no recorded motion, so only the build that recorded it can draw it";
  return m;
}

ReplayReport replay_session(const Session& session, const ArmModel& model, const SceneDef& scene,
                            const std::function<void(const Game&)>& on_step) {
  ReplayReport report;
  Game game(model, scene, options_from_header(session.header));
  auto advance_to = [&](uint64_t step) {
    while (game.world().step_count() < step) {
      game.step();
      ++report.steps;
      if (on_step) on_step(game);
    }
  };
  for (const SessionEntry& e : session.entries) {
    advance_to(e.step);
    switch (e.type) {
      case EntryType::kCommand: {
        ++report.commands;
        const std::string op = e.body.value("op", "");
        const std::string source = e.body.value("source", "player");
        if (op == "select" && source != "autoplay") {
          if (!e.body.contains("block") || !e.body["block"].is_number_unsigned()) {
            report.message = "command at step " + std::to_string(e.step) + ": block: expected an id";
            return report;
          }
          if (const auto refused = game.select(e.body["block"].get<uint32_t>(), source)) {
            report.first_mismatch_step = e.step;
            report.message = divergence_message(session, e.step) +
                             ": the recorded selection was refused on replay: " + refused->message;
            return report;
          }
        }
        if (op == "move_arm") {
          // a lab motion (issue 9): the recorded waypoints, exactly
          std::string why;
          const auto move = move_from_json(e.body, why);
          if (!move) {
            report.message = "command at step " + std::to_string(e.step) + ": " + why;
            return report;
          }
          if (const auto refused = game.move_arm(move->first, move->second, source)) {
            report.first_mismatch_step = e.step;
            report.message = divergence_message(session, e.step) +
                             ": the recorded arm motion was refused on replay: " + refused->message;
            return report;
          }
        }
        // autoplay chooses by itself, deterministically, inside Game::step
        break;
      }
      case EntryType::kHash: {
        ++report.hashes_checked;
        const uint64_t actual = game.world().state_hash();
        if (actual != e.hash) {
          report.first_mismatch_step = e.step;
          report.expected_hash = e.hash;
          report.actual_hash = actual;
          report.message = divergence_message(session, e.step) + " (the state hash differs: recorded " +
                           hash_to_hex(e.hash) + ", replayed " + hash_to_hex(actual) + ")";
          return report;
        }
        break;
      }
      case EntryType::kTurn:
      case EntryType::kEnd:
        break;
    }
  }
  report.turns = game.history();
  report.ok = true;
  report.message = "replayed " + std::to_string(report.steps) + " steps, " +
                   std::to_string(report.hashes_checked) + " hashes matched";
  return report;
}

}  // namespace jenga::game
