// The game's routes: GET /api/state, POST /api/select, GET /api/pick,
// POST /api/game, POST /api/camera. A select and a new game are decided by
// the sim thread (GameRuntime::select / new_game) and the answer says what
// it decided: 202 when the game acts on it, the refusal's 4xx otherwise.
#pragma once

#include <optional>

#include "web/routes.h"
#include "web/runtime.h"

namespace jenga::web {

void register_game_routes(Router& router);

// "width" and "height" of a pick's query: the size of the viewer's picture
// clicked (nullopt when not given); false after writing the 4xx
bool read_shown_size_query(const httplib::Request& req, std::optional<StreamSize>& shown, httplib::Response& res);

}  // namespace jenga::web
