#include "web/game_routes.h"

#include <httplib.h>

#include <cmath>

#include "web/api.h"
#include "web/codec.h"

namespace jenga::web {

namespace {

using nlohmann::json;

// every game mode's name, from the enum itself (to_string says "unknown"
// past the last one), so the API lists the modes the game has
std::vector<std::string> mode_names() {
  std::vector<std::string> names;
  for (int i = 0; i < 64; ++i) {
    const std::string name = game::to_string(static_cast<game::Mode>(i));
    if (name == "unknown") break;
    names.push_back(name);
  }
  return names;
}

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (size_t i = 0; i < words.size(); ++i) out += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
  return out;
}

}  // namespace

void register_game_routes(Router& r, GameRuntime& rt) {
  const json e400 = error_response("malformed request (the message names the field)");

  r.get("/api/state",
        {{"summary", "The whole game state"},
         {"description",
          "Tower (every block: id, level, slot, pose, legal and why not), arms (joints, tool pose, phase), "
          "the turn in progress and the queued one, score, players, mode, last outcome, simulated time, "
          "real-time factor, camera and stream size."},
         {"responses", {{"200", json_response("the state")}}}},
        [&rt](const httplib::Request&, httplib::Response& res) {
          const auto p = rt.published();
          json state = p->state_json();
          state["real_time_factor"] = rt.real_time_factor();
          state["camera"] = view_json(rt.view());
          state["stream"] = {{"width", rt.options().stream_width}, {"height", rt.options().stream_height}};
          set_json(res, 200, state);
        });

  r.post(
      "/api/select",
      {{"summary", "Select a block to play: starts a turn, or queues the block behind the turn under way"},
       {"description",
        "The simulation decides at its next step and the answer is its decision: 202 means the game acts on "
        "the block (queued false: its turn has started; queued true: it is next, its push starts once the "
        "block in play is in the cup). A refusal is the 4xx of its code."},
       {"requestBody", json_body({{"type", "object"},
                                  {"description", "either block or pixel"},
                                  {"properties",
                                   {{"block", {{"type", "integer"}, {"minimum", 0}}},
                                    {"pixel",
                                     {{"type", "array"},
                                      {"items", {{"type", "number"}}},
                                      {"minItems", 2},
                                      {"maxItems", 2},
                                      {"description", "[x, y] in the live stream's picture"}}}}}})},
       {"responses",
        {{"202", json_response("accepted: {accepted, block, queued}; the state's turn or next names the block")},
         {"400", e400},
         {"404", error_response("no such block")},
         {"409", error_response("busy (a turn is under way and a block is already queued, or it is a "
                                "two-player game), or the tower has fallen")},
         {"422", error_response("the block may not be taken (illegal, tight, risky, cannot_take), or no block is "
                                "under the pixel")},
         {"503", error_response("the simulation did not take the command in time (nothing changed)")}}}},
      [&rt](const httplib::Request& req, httplib::Response& res) {
        json body;
        if (!parse_body(req, res, body)) return;
        uint32_t block = 0;
        if (body.contains("block") && body.contains("pixel"))
          return set_error(res, 400, "bad_request", "give either block or pixel, not both");
        if (body.contains("block")) {
          const auto id = read_block_id(body, "block", res);
          if (!id) return;
          block = *id;
        } else if (body.contains("pixel")) {
          const auto px = read_pixel(body, "pixel", rt.options().stream_width, rt.options().stream_height, res);
          if (!px) return;
          const auto hit = rt.pick(px->x(), px->y());
          if (!hit)
            return set_error(res, 422, "no_block",
                             "no block under pixel (" + std::to_string(std::lround(px->x())) + ", " +
                                 std::to_string(std::lround(px->y())) + "): click on a block of the tower");
          block = hit->id;
        } else {
          return set_error(res, 400, "bad_request", "missing field: block (an id) or pixel ([x, y])");
        }
        // the sim thread decides, with the policy the state shows
        const auto answer = rt.select(block);
        if (!answer) return set_not_taken(res);
        if (answer->refusal) return set_refusal(res, *answer->refusal);
        set_json(res, 202, {{"accepted", true}, {"block", answer->selection->block}, {"queued", answer->selection->queued}});
      });

  r.get("/api/pick",
        {{"summary", "Which block is under a pixel of the live stream, and whether it may be taken"},
         {"parameters",
          {query_param("x", "pixel column", {{"type", "number"}}, true),
           query_param("y", "pixel row", {{"type", "number"}}, true)}},
         {"responses",
          {{"200", json_response("the block (null when none) with level, slot, legal, why_not")}, {"400", e400}}}},
        [&rt](const httplib::Request& req, httplib::Response& res) {
          const auto x = read_query_number(req, "x", 0, rt.options().stream_width, res);
          if (!x) return;
          const auto y = read_query_number(req, "y", 0, rt.options().stream_height, res);
          if (!y) return;
          const auto p = rt.published();
          const auto hit = rt.pick(*p, *x, *y);
          if (!hit) return set_json(res, 200, {{"block", nullptr}});
          // the selection policy's answer, as of the snapshot the pick used
          const auto refusal = p->game.can_select(hit->id);
          json out = {{"block", hit->id},
                      {"point", vec_json(hit->point_W)},
                      {"legal", !refusal},
                      {"level", nullptr},
                      {"slot", nullptr}};
          if (const game::BlockView* b = p->game.block(hit->id); b && b->slot) {
            out["level"] = b->slot->level;
            out["slot"] = b->slot->slot;
          }
          if (refusal) {
            out["why_not"] = refusal->message;
            out["why_not_code"] = refusal->code;
          }
          set_json(res, 200, out);
        });

  r.post("/api/game",
         {{"summary", "Start a new game"},
          {"description", "The simulation makes the new game at its next step; 202 once it has."},
          {"requestBody", json_body({{"type", "object"},
                                     {"properties",
                                      {{"levels", {{"type", "integer"}, {"minimum", 1}}},
                                       {"seed", {{"type", "integer"}, {"minimum", 0}}},
                                       {"mode", {{"type", "string"}, {"enum", mode_names()}}}}}},
                                    false)},
          {"responses",
           {{"202", json_response("the new game has started")},
            {"400", e400},
            {"422", error_response("unknown mode, or a game that cannot be made")},
            {"503", error_response("the simulation did not take the command in time (nothing changed)")}}}},
         [&rt](const httplib::Request& req, httplib::Response& res) {
           json body;
           if (!parse_body(req, res, body)) return;
           NewGameRequest g;
           g.levels = rt.options().levels;
           if (body.contains("levels")) {
             const auto v = read_int(body, "levels", 1, rt.scene().max_levels, res);
             if (!v) return;
             g.levels = static_cast<int>(*v);
           }
           if (body.contains("seed")) {
             const auto v = read_int(body, "seed", 0, 1LL << 53, res);
             if (!v) return;
             g.seed = static_cast<uint64_t>(*v);
           }
           if (body.contains("mode")) {
             if (!body["mode"].is_string()) return set_error(res, 400, "bad_request", "mode: expected a string");
             const auto m = game::mode_from_string(body["mode"]);
             if (!m) return set_error(res, 422, "bad_mode", "mode: one of " + joined(mode_names()));
             g.mode = *m;
           }
           const auto answer = rt.new_game(g);
           if (!answer) return set_not_taken(res);
           if (answer->refusal) return set_refusal(res, *answer->refusal);
           set_json(res, 202, {{"accepted", true}, {"levels", g.levels}, {"seed", g.seed}, {"mode", game::to_string(g.mode)}});
         });

  r.post("/api/camera",
         {{"summary", "Move the live stream's camera"},
          {"requestBody", json_body({{"type", "object"},
                                     {"properties",
                                      {{"azimuth", {{"type", "number"}, {"description", "rad"}}},
                                       {"elevation", {{"type", "number"}, {"description", "rad"}}},
                                       {"distance", {{"type", "number"}, {"description", "m"}}},
                                       {"target", {{"$ref", "#/components/schemas/Vector3"}}}}}})},
          {"responses",
           {{"200", json_response("the camera now")},
            {"400", e400},
            {"422", error_response("a value out of range")}}}},
         [&rt](const httplib::Request& req, httplib::Response& res) {
           json body;
           if (!parse_body(req, res, body)) return;
           OrbitView v = rt.view();
           if (!read_view(body, v, res)) return;
           rt.set_view(v);
           set_json(res, 200, view_json(v));
         });
}

}  // namespace jenga::web
