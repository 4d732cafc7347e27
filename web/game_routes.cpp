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

// where a pixel is read: the camera and state of the frame the user clicked,
// or a viewer's camera (on the latest state), or the default stream's
struct PickView {
  Camera camera;
  std::shared_ptr<const Published> state;
};

std::optional<PickView> pick_view(GameRuntime& rt, const std::string& viewer, std::optional<uint64_t> frame,
                                  std::optional<StreamSize> shown, httplib::Response& res) {
  if (frame) {
    const auto f = rt.frame(*frame);
    if (!f) {
      set_error(res, 410, "frame_gone",
                "frame " + std::to_string(*frame) +
                    " is not kept any more (or never went out): frames are kept for about two seconds; click again");
      return std::nullopt;
    }
    if (f->playback) {
      set_error(res, 409, "frame_is_recording",
                "frame " + std::to_string(*frame) +
                    " shows a recorded game, not the live one: go back to the live game to play");
      return std::nullopt;
    }
    return PickView{f->camera, f->state};
  }
  if (!viewer.empty() && rt.playback_of(viewer)) {
    set_error(res, 409, "frame_is_recording",
              "viewer " + viewer + " is watching a recorded game, not the live one: go back to the live game to play");
    return std::nullopt;
  }
  if (!viewer.empty() && !rt.viewers().contains(viewer)) {
    set_error(res, 404, "unknown_viewer", "no viewer '" + viewer + "' in this room (POST api/viewers makes one)");
    return std::nullopt;
  }
  return PickView{shown ? rt.viewer_camera(viewer, *shown) : rt.viewer_camera(viewer), rt.published()};
}

// the size of the picture the client shows, [w, h], within the streams' limits
bool read_shown_size(const json& body, std::optional<StreamSize>& shown, httplib::Response& res) {
  if (!body.contains("size")) return true;
  const json& v = body["size"];
  if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer()) {
    set_error(res, 400, "bad_request", "size: expected [width, height] in pixels (the picture clicked)");
    return false;
  }
  const int w = v[0], h = v[1];
  if (w < kMinStreamSide || w > kMaxStreamWidth || h < kMinStreamSide || h > kMaxStreamHeight) {
    set_error(res, 422, "out_of_range",
              "size: " + std::to_string(kMinStreamSide) + ".." + std::to_string(kMaxStreamWidth) + " x " +
                  std::to_string(kMinStreamSide) + ".." + std::to_string(kMaxStreamHeight) + " pixels");
    return false;
  }
  shown = StreamSize{w, h};
  return true;
}

// "viewer" and "frame" of a select's body
bool read_pick_fields(const json& body, std::string& viewer, std::optional<uint64_t>& frame, httplib::Response& res) {
  if (body.contains("viewer")) {
    if (!body["viewer"].is_string()) {
      set_error(res, 400, "bad_request", "viewer: expected a viewer id (a string)");
      return false;
    }
    viewer = body["viewer"];
  }
  if (body.contains("frame")) {
    const auto f = read_int(body, "frame", 1, 1LL << 53, res);
    if (!f) return false;
    frame = static_cast<uint64_t>(*f);
  }
  return true;
}

}  // namespace

bool read_shown_size_query(const httplib::Request& req, std::optional<StreamSize>& shown, httplib::Response& res) {
  if (!req.has_param("width") && !req.has_param("height")) return true;
  const auto w = read_query_number(req, "width", kMinStreamSide, kMaxStreamWidth, res);
  if (!w) return false;
  const auto h = read_query_number(req, "height", kMinStreamSide, kMaxStreamHeight, res);
  if (!h) return false;
  shown = StreamSize{static_cast<int>(*w), static_cast<int>(*h)};
  return true;
}

namespace {

json viewer_json(const GameRuntime& rt, const ViewerInfo& v) {
  return {{"id", v.id},
          {"own_camera", v.own.has_value()},
          {"camera", v.own ? view_json(*v.own) : json(nullptr)},
          {"view", view_json(rt.view_of(v.id))},  // what it shows (its own, the one it follows, or the default)
          {"follows", v.follows.empty() ? json(nullptr) : json(v.follows)},
          {"width", v.width},
          {"height", v.height},
          {"streams", v.streams}};
}

}  // namespace

void register_game_routes(Router& r) {
  const json e400 = error_response("malformed request (the message names the field)");

  r.room_get("/api/state",
        {{"summary", "The whole game state"},
         {"description",
          "Tower (every block: id, level, slot, pose, legal and why not), arms (joints, tool pose, phase), "
          "the turn in progress and the queued one, score, players, mode, last outcome, simulated time, "
          "real-time factor, camera and stream size."},
         {"responses", {{"200", json_response("the state")}}}},
        [](const std::shared_ptr<GameRuntime>& room, const httplib::Request&, httplib::Response& res) {
        GameRuntime& rt = *room;
          const auto p = rt.published();
          json state = p->state_json();
          state["real_time_factor"] = rt.real_time_factor();
          state["camera"] = view_json(rt.view());
          state["stream"] = {{"width", rt.options().stream_width}, {"height", rt.options().stream_height}};
          set_json(res, 200, state);
        });

  r.room_post(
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
                                      {"description", "[x, y] in the picture of `viewer` or of `frame`, else of the default stream"}}},
                                    {"viewer", {{"type", "string"}, {"description", "the viewer whose picture was clicked (its camera and size)"}}},
                                    {"frame", {{"type", "integer"}, {"description", "the X-Frame-Id of the picture clicked: its camera and the state it showed"}}},
                                    {"size", {{"type", "array"}, {"items", {{"type", "integer"}}}, {"minItems", 2}, {"maxItems", 2},
                                              {"description", "[width, height] of the viewer's picture clicked (default: its stream's size now)"}}}}}})},
       {"responses",
        {{"202", json_response("accepted: {accepted, block, queued}; the state's turn or next names the block")},
         {"400", e400},
         {"404", error_response("no such block")},
         {"409", error_response("busy (a turn is under way and a block is already queued, or it is a "
                                "two-player game), or the tower has fallen")},
         {"410", error_response("the frame is not kept any more (frame_gone)")},
         {"422", error_response("the block may not be taken (illegal, tight, risky, cannot_take), or no block is "
                                "under the pixel")},
         {"503", error_response("the simulation did not take the command in time (nothing changed)")}}}},
      [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        GameRuntime& rt = *room;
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
          std::string viewer;
          std::optional<uint64_t> frame;
          std::optional<StreamSize> shown;
          if (!read_pick_fields(body, viewer, frame, res) || !read_shown_size(body, shown, res)) return;
          const auto at = pick_view(rt, viewer, frame, shown, res);
          if (!at) return;
          const auto px = read_pixel(body, "pixel", at->camera.width, at->camera.height, res);
          if (!px) return;
          const auto hit = pick_block(at->camera, px->x(), px->y(), at->state->boxes);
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

  r.room_get("/api/pick",
        {{"summary", "Which block is under a pixel of the live stream, and whether it may be taken"},
         {"parameters",
          {query_param("x", "pixel column", {{"type", "number"}}, true),
           query_param("y", "pixel row", {{"type", "number"}}, true),
           query_param("viewer", "the viewer whose picture it is (its camera and size)", {{"type", "string"}}),
           query_param("frame", "the X-Frame-Id of the picture: its camera and the state it showed", {{"type", "integer"}}),
           query_param("width", "of the viewer's picture (with height; default: its stream's size now)", {{"type", "integer"}}),
           query_param("height", "of the viewer's picture", {{"type", "integer"}})}},
         {"responses",
          {{"200", json_response("the block (null when none) with level, slot, legal, why_not")},
           {"400", e400},
           {"404", error_response("no such viewer (unknown_viewer), or no such room")},
           {"410", error_response("the frame is not kept any more (frame_gone)")}}}},
        [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        GameRuntime& rt = *room;
          const std::string viewer = req.has_param("viewer") ? req.get_param_value("viewer") : "";
          std::optional<uint64_t> frame;
          if (req.has_param("frame")) {
            const auto f = read_query_number(req, "frame", 1, 9.0e15, res);
            if (!f) return;
            frame = static_cast<uint64_t>(*f);
          }
          std::optional<StreamSize> shown;
          if (!read_shown_size_query(req, shown, res)) return;
          const auto at = pick_view(rt, viewer, frame, shown, res);
          if (!at) return;
          const auto x = read_query_number(req, "x", 0, at->camera.width, res);
          if (!x) return;
          const auto y = read_query_number(req, "y", 0, at->camera.height, res);
          if (!y) return;
          const auto& p = at->state;
          const auto hit = pick_block(at->camera, *x, *y, p->boxes);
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

  r.room_post("/api/game",
         {{"summary", "Start a new game"},
          {"description", "The simulation makes the new game at its next step; 202 once it has."},
          {"requestBody", json_body({{"type", "object"},
                                     {"properties",
                                      {{"levels", {{"type", "integer"}, {"minimum", 1}}},
                                       {"seed", {{"type", "integer"}, {"minimum", 0}}},
                                       {"mode", {{"type", "string"}, {"enum", mode_names()}}},
                                       {"autoplay",
                                        {{"type", "string"},
                                         {"enum", {"honest", "lookahead"}},
                                         {"description",
                                          "autoplay mode: honest (the robots' own careful choice, the default) or "
                                          "lookahead (each choice from the hints)"}}}}}},
                                    false)},
          {"responses",
           {{"202", json_response("the new game has started")},
            {"400", e400},
            {"422", error_response("unknown mode, or a game that cannot be made")},
            {"503", error_response("the simulation did not take the command in time (nothing changed)")}}}},
         [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        GameRuntime& rt = *room;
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
           if (body.contains("autoplay")) {
             if (!body["autoplay"].is_string() || (body["autoplay"] != "honest" && body["autoplay"] != "lookahead"))
               return set_error(res, 422, "bad_autoplay", "autoplay: honest or lookahead");
             if (g.mode != game::Mode::kAutoplay)
               return set_error(res, 422, "bad_autoplay", "autoplay: only for a game of mode autoplay");
             g.lookahead = body["autoplay"] == "lookahead";
           }
           const auto answer = rt.new_game(g);
           if (!answer) return set_not_taken(res);
           if (answer->refusal) return set_refusal(res, *answer->refusal);
           json out = {{"accepted", true}, {"levels", g.levels}, {"seed", g.seed}, {"mode", game::to_string(g.mode)}};
           if (g.mode == game::Mode::kAutoplay) out["autoplay"] = g.lookahead ? "lookahead" : "honest";
           set_json(res, 202, out);
         });

  r.room_get("/api/hints",
        {{"summary", "Look-ahead hints: what the push of each legal block would do"},
         {"description",
          "While the room's hints are on, every legal block is tried in a fork of the live physics whenever the "
          "tower is at rest between turns (the same push and pull as the real turn, judged the same way). "
          "status: off, waiting (why says for what), computing (tried of total so far) or ready. The hints are "
          "only ever those of the tower the room shows now: rest_key is the state's (as in api/state), "
          "state_hash and step name the exact state they were forked from. An SSE event 'hints' comes with "
          "each block tried."},
         {"responses", {{"200", json_response("the hints")}}}},
        [](const std::shared_ptr<GameRuntime>& room, const httplib::Request&, httplib::Response& res) {
          const auto p = room->published();
          std::string why;
          json out = {{"on", p->hints_on},
                      {"status", p->hints_status(&why)},
                      {"lookahead", p->lookahead},
                      {"rest_key", game::hash_to_hex(p->rest_key)}};
          if (!why.empty()) out["why"] = why;
          json list = json::array();
          if (p->hints) {
            out["tried"] = p->hints->hints.size();
            out["total"] = p->hints->blocks.size();
            out["state_hash"] = game::hash_to_hex(p->hints->state_hash);
            out["step"] = p->hints->step;
            out["wall_seconds"] = p->hints->wall_seconds;
            for (const auto& [block, h] : p->hints->hints) list.push_back(hint_json(h));
          }
          out["hints"] = list;
          set_json(res, 200, out);
        });

  r.room_post("/api/hints",
         {{"summary", "Turn the room's hints on or off"},
          {"description",
           "Off by default (in a two-player game they would be a cheat: each new two-player game turns them "
           "off). The look-ahead opponent keeps them on (409)."},
          {"requestBody", json_body({{"type", "object"},
                                     {"required", {"on"}},
                                     {"properties", {{"on", {{"type", "boolean"}}}}}})},
          {"responses",
           {{"200", json_response("the switch as it now is")},
            {"400", e400},
            {"409", error_response("the look-ahead opponent plays: its hints stay on")}}}},
         [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
           json body;
           if (!parse_body(req, res, body)) return;
           if (!body.contains("on") || !body["on"].is_boolean())
             return set_error(res, 400, "bad_request", "on: expected true or false");
           if (!room->set_hints(body["on"].get<bool>()))
             return set_error(res, 409, "hints_needed",
                              "the look-ahead opponent chooses from the hints: they stay on in this game");
           set_json(res, 200, {{"on", room->hints_on()}});
         });

  r.room_post("/api/camera",
         {{"summary", "Move a viewer's camera, or the room's default view"},
          {"description",
           "With viewer: only that viewer's picture turns (its own camera), or it follows another viewer "
           "(follow), or goes back to the room's default view (reset). Without viewer: the room's default view, "
           "which every viewer without a camera of its own sees."},
          {"requestBody", json_body({{"type", "object"},
                                     {"properties",
                                      {{"viewer", {{"type", "string"}}},
                                       {"follow", {{"type", "string"}, {"description", "a viewer to show the view of"}}},
                                       {"reset", {{"type", "boolean"}}},
                                       {"azimuth", {{"type", "number"}, {"description", "rad"}}},
                                       {"elevation", {{"type", "number"}, {"description", "rad"}}},
                                       {"distance", {{"type", "number"}, {"description", "m"}}},
                                       {"target", {{"$ref", "#/components/schemas/Vector3"}}}}}})},
          {"responses",
           {{"200", json_response("the camera now (of the viewer, or the default view)")},
            {"400", e400},
            {"404", error_response("no such viewer (unknown_viewer)")},
            {"422", error_response("a value out of range, or a follow that cannot be (itself, a cycle)")}}}},
         [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
           GameRuntime& rt = *room;
           json body;
           if (!parse_body(req, res, body)) return;
           if (!body.contains("viewer")) {
             if (body.contains("follow") || body.contains("reset"))
               return set_error(res, 400, "bad_request", "follow and reset are for a viewer: give viewer too");
             OrbitView v = rt.view();
             if (!read_view(body, v, res)) return;
             rt.set_view(v);
             return set_json(res, 200, view_json(v));
           }
           if (!body["viewer"].is_string()) return set_error(res, 400, "bad_request", "viewer: expected a viewer id (a string)");
           const std::string viewer = body["viewer"];
           if (!rt.viewers().contains(viewer))
             return set_error(res, 404, "unknown_viewer", "no viewer '" + viewer + "' in this room");
           const bool moves = body.contains("azimuth") || body.contains("elevation") || body.contains("distance") ||
                              body.contains("target");
           if ((body.contains("follow") ? 1 : 0) + (body.contains("reset") ? 1 : 0) + (moves ? 1 : 0) > 1)
             return set_error(res, 400, "bad_request", "give one of: camera values, follow, reset");
           if (body.contains("reset")) {
             if (!body["reset"].is_boolean()) return set_error(res, 400, "bad_request", "reset: expected true or false");
             if (body["reset"].get<bool>()) rt.viewers().reset(viewer);
           } else if (body.contains("follow")) {
             if (!body["follow"].is_string()) return set_error(res, 400, "bad_request", "follow: expected a viewer id");
             const std::string leader = body["follow"];
             if (!rt.viewers().contains(leader))
               return set_error(res, 404, "unknown_viewer", "no viewer '" + leader + "' to follow in this room");
             if (const auto why = rt.viewers().follow(viewer, leader)) return set_error(res, 422, "bad_follow", *why);
           } else {
             // a viewer's first move starts from what it saw
             OrbitView v = rt.view_of(viewer);
             if (!read_view(body, v, res)) return;
             rt.viewers().set_view(viewer, v);
           }
           const auto info = rt.viewers().info(viewer);
           if (!info) return set_error(res, 404, "unknown_viewer", "no viewer '" + viewer + "' in this room");
           json out = view_json(rt.view_of(viewer));
           out["viewer"] = viewer_json(rt, *info);
           set_json(res, 200, out);
         });

  r.room_post("/api/viewers",
              {{"summary", "A new viewer of the room: an id for its picture stream, camera and clicks"},
               {"responses",
                {{"201", json_response("{viewer: id, ...}")},
                 {"503", error_response("the room has as many viewers as it keeps (too_many_viewers)")}}}},
              [](const std::shared_ptr<GameRuntime>& room, const httplib::Request&, httplib::Response& res) {
                const auto id = room->viewers().add();
                if (!id) {
                  res.set_header("Retry-After", "30");
                  return set_error(res, 503, "too_many_viewers",
                                   "this room keeps " + std::to_string(room->options().max_viewers) +
                                       " viewers at most; idle ones are forgotten after two minutes");
                }
                json out = viewer_json(*room, *room->viewers().info(*id));
                out["viewer"] = *id;
                set_json(res, 201, out);
              });

  // issue 19: a viewer watches a recorded session through its own stream
  const json playback_body = {
      {"type", "object"},
      {"required", {"viewer"}},
      {"properties",
       {{"viewer", {{"type", "string"}, {"description", "the viewer whose picture plays the recording"}}},
        {"session", {{"type", "string"}, {"description", "a session id (GET /api/sessions): start watching it"}}},
        {"t", {{"type", "number"}, {"description", "seek: s from the recording's start, 0..duration"}}},
        {"speed", {{"type", "number"}, {"minimum", kMinPlaybackSpeed}, {"maximum", kMaxPlaybackSpeed}}},
        {"playing", {{"type", "boolean"}, {"description", "play (true) or pause (false)"}}},
        {"live", {{"type", "boolean"}, {"description", "true: back to the live game"}}}}}};
  r.room_post(
      "/api/playback",
      {{"summary", "Watch a recorded session in a viewer's picture: start, play, pause, seek, speed, or back to live"},
       {"description",
        "The viewer's stream draws the session's recorded motion (format 2) at the viewer's own clock, with "
        "its own camera; no physics runs. Clicks on such a picture are refused (frame_is_recording). A bad "
        "field changes nothing."},
       {"requestBody", json_body(playback_body)},
       {"responses",
        {{"200", json_response("{session, t, duration, speed, playing, ended, cut, recorded_by, format, turns}, "
                               "or {live: true}")},
         {"400", error_response("malformed body")},
         {"404", error_response("no such viewer (unknown_viewer) or session (unknown_session)")},
         {"409", error_response("the viewer watches the live game: give a session (no_playback)")},
         {"422", error_response("the session cannot be watched (bad_session, no_motion), or t or speed is out "
                                "of range (out_of_range)")}}}},
      [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        GameRuntime& rt = *room;
        json body;
        if (!parse_body(req, res, body)) return;
        if (!body.contains("viewer") || !body["viewer"].is_string())
          return set_error(res, 400, "bad_request", "viewer: expected a viewer id (a string)");
        const std::string viewer = body["viewer"];
        if (!rt.viewers().contains(viewer))
          return set_error(res, 404, "unknown_viewer", "no viewer '" + viewer + "' in this room (POST api/viewers makes one)");
        for (const char* f : {"t", "speed"})
          if (body.contains(f) && !body[f].is_number())
            return set_error(res, 400, "bad_request", std::string(f) + ": expected a number");
        for (const char* f : {"playing", "live"})
          if (body.contains(f) && !body[f].is_boolean())
            return set_error(res, 400, "bad_request", std::string(f) + ": expected true or false");
        if (body.contains("session") && !body["session"].is_string())
          return set_error(res, 400, "bad_request", "session: expected a session id (a string)");
        const auto now = Playback::Clock::now();
        if (body.value("live", false)) {
          rt.set_playback(viewer, nullptr);
          return set_json(res, 200, {{"live", true}, {"viewer", viewer}});
        }
        std::shared_ptr<Playback> pb;
        bool fresh = false;
        try {
          if (body.contains("session")) {
            pb = Playback::open(rt.options().sessions_dir, body["session"], rt.scene().physics.dt, now);
            fresh = true;
          } else {
            pb = rt.playback_of(viewer);
            if (!pb)
              return set_error(res, 409, "no_playback",
                               "viewer " + viewer + " watches the live game: give a session to watch one");
          }
          // every field checked before any is applied: a bad one changes nothing
          const bool seek = body.contains("t"), respeed = body.contains("speed");
          const double t = seek ? body["t"].get<double>() : 0.0;
          const double speed = respeed ? body["speed"].get<double>() : 1.0;
          if (seek) pb->check_seek(t);
          if (respeed) Playback::check_speed(speed);
          if (seek) pb->seek(t, now);
          if (respeed) pb->set_speed(speed, now);
          if (body.contains("playing")) pb->set_playing(body["playing"].get<bool>(), now);
        } catch (const PlaybackError& e) {
          return set_error(res, e.status(), e.code(), e.what());
        }
        if (fresh) rt.set_playback(viewer, pb);
        json out = pb->status(now);
        out["viewer"] = viewer;
        set_json(res, 200, out);
      });

  r.room_get("/api/playback",
             {{"summary", "What a viewer's picture plays: a recording's clock, or the live game"},
              {"parameters", {query_param("viewer", "the viewer", {{"type", "string"}}, true)}},
              {"responses",
               {{"200", json_response("the playback's status (as POST answers), or {live: true}")},
                {"400", error_response("no viewer given")},
                {"404", error_response("no such viewer (unknown_viewer)")}}}},
             [](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
               const std::string viewer = req.get_param_value("viewer");
               if (viewer.empty()) return set_error(res, 400, "bad_request", "viewer: give ?viewer=ID");
               if (!room->viewers().contains(viewer))
                 return set_error(res, 404, "unknown_viewer", "no viewer '" + viewer + "' in this room");
               const auto pb = room->playback_of(viewer);
               json out = pb ? pb->status(Playback::Clock::now()) : json{{"live", true}};
               out["viewer"] = viewer;
               set_json(res, 200, out);
             });

  r.room_get("/api/viewers",
             {{"summary", "The room's viewers: who has a camera of their own, who follows whom"},
              {"responses", {{"200", json_response("{viewers: [...], renders, draws, repeats}")}}}},
             [](const std::shared_ptr<GameRuntime>& room, const httplib::Request&, httplib::Response& res) {
               json list = json::array();
               for (const ViewerInfo& v : room->viewers().list()) list.push_back(viewer_json(*room, v));
               set_json(res, 200, {{"viewers", list}, {"renders", room->renders()}, {"draws", room->draws()}, {"repeats", room->repeats()}});
             });
}

}  // namespace jenga::web
