// The REST and event JSON, made in one place from the typed snapshots
// (game::GameSnapshot, WorldSnapshot) at the edge of the web layer: the sim
// thread never builds presentation JSON. The session's JSON is the game's
// own (game/session_codec.h); a turn result here is the session's record.
#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/physics/world_types.h"
#include "game/game_snapshot.h"
#include "game/hints.h"

namespace jenga::web {

// a pose: position (m), quaternion [w, x, y, z], roll/pitch/yaw (rad) and the
// 4x4 matrix (rows); the one pose schema of the API and the CLI
nlohmann::json pose_json(const Eigen::Isometry3d& X);
nlohmann::json vec_json(const Eigen::Vector3d& v);
nlohmann::json joints_json(const JointVector& q);

// a turn's result (the session's record of it)
nlohmann::json turn_json(const game::TurnResult& r);
// the whole state (tower, arms, turn, next, score, build, recent history)
nlohmann::json state_json(const game::GameSnapshot& game, const WorldSnapshot& world);

// one block's hint (game/hints.h): the prediction and its numbers
nlohmann::json hint_json(const game::Hint& h);

// the HTTP status of a refused command's code: 404 unknown_block, 409 for
// what waiting or a new game mends (busy, tower_fallen, build_failed), 422
// for a block that may not be taken, 500 for an internal error
int refusal_status(const std::string& code);

}  // namespace jenga::web
