// Re-running a recorded session headless (DESIGN.md "Determinism"): the same
// binary and the same session file reach the same state, checked at every
// recorded state hash; the first step whose hash differs is reported.
#pragma once

#include <functional>
#include <optional>

#include "game/game.h"
#include "game/session.h"

namespace jenga::game {

struct ReplayReport {
  bool ok = false;
  uint64_t steps = 0;          // steps re-run
  int hashes_checked = 0;
  int commands = 0;
  std::optional<uint64_t> first_mismatch_step;
  uint64_t expected_hash = 0, actual_hash = 0;
  std::vector<TurnResult> turns;
  std::string message;
};

// what a replay that disagrees with `session` at `step` says: which build
// recorded it, where this one diverges, and whether the recorded motion can
// still be drawn ("recorded by B; this build's physics diverges at step S; ...")
std::string divergence_message(const Session& session, uint64_t step);

// the game options a session was recorded with
GameOptions options_from_header(const SessionHeader& header);

// replays `session`; `on_step` (optional) sees the game after every step, for
// rendering an export. Stops at the first mismatch.
ReplayReport replay_session(const Session& session, const ArmModel& model, const SceneDef& scene,
                            const std::function<void(const Game&)>& on_step = {});

}  // namespace jenga::game
