#include "web/server.h"

#include <httplib.h>
#include <malloc.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "engine/imaging/jpeg.h"
#include "engine/imaging/png_codec.h"
#include "web/api.h"
#include "web/export_routes.h"
#include "web/game_routes.h"
#include "web/http_transport.h"
#include "web/lab_routes.h"

namespace jenga::web {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr auto kStreamPoll = std::chrono::milliseconds(100);  // streams notice stop() this fast
// a one-off picture takes a frame's time (tens of ms at 2048 px); past this the
// render thread is stuck or gone and the request answers 503 instead of waiting
constexpr auto kRenderWait = std::chrono::seconds(2);
constexpr int kMaxFrameSide = 2048;                           // px, /frame.jpg size limit
constexpr int kMmapThreshold = 256 * 1024;                    // bytes: see Server::Server

const char* mime_of(const std::string& ext) {
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".json") return "application/json";
  return nullptr;
}

}  // namespace

Server::Server(GameRuntime& runtime, const ServerOptions& options)
    : runtime_(runtime),
      options_(options),
      http_(std::make_unique<HardenedHttp>()),
      rooms_(std::make_unique<Rooms>(runtime, options.rooms)),
      router_(std::make_unique<Router>(*http_)) {
  if (options_.ui_dir.empty()) options_.ui_dir = JENGA_UI_DIR;
  // blocks of this size and up (pictures, meshes, worlds) get pages of their
  // own and give them back when freed. glibc's threshold otherwise rises to
  // the largest block freed so far, and then a closed room's pictures and
  // worlds are freed into the arenas of the threads that made them, which
  // keep the pages (200 room cycles: RSS +29 MB, +15 MB with it fixed)
  mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  const size_t workers = static_cast<size_t>(options_.max_pictures + options_.max_events + options_.rest_threads);
  http_->new_task_queue = [this, workers] { return http_->make_pool(workers); };
  http_->set_limits(options_.connections);
  http_->set_payload_max_length(options_.max_payload);
  http_->set_keep_alive_timeout(2);
  http_->set_read_timeout(5, 0);
  http_->set_write_timeout(5, 0);
  http_->set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "internal error";
        try {
          if (ep) std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        set_error(res, 500, "internal", what);
      });
  http_->set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    // only fill bodies nobody wrote (httplib's own 400/404/413/...)
    if (!res.body.empty()) return;
    const char* code = res.status == 404   ? "not_found"
                       : res.status == 413 ? "payload_too_large"
                       : res.status == 405 ? "method_not_allowed"
                       : res.status == 414 ? "uri_too_long"
                                           : "bad_request";
    set_error(res, res.status, code,
              res.status == 404
                  ? "no such resource: " + req.path
                  : "the request was refused (HTTP " + std::to_string(res.status) + ")");
  });
  http_->set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    // runs before httplib reads any body. The framing must be unambiguous, or
    // a body could be read as the next request (smuggling); a refusal here is
    // a 400, after which HardenedHttp ends the connection, unread bytes and all
    const auto refuse = [&res](const std::string& code, const std::string& message) {
      set_error(res, 400, code, message);
      return httplib::Server::HandlerResponse::Handled;
    };
    const size_t lengths = req.get_header_value_count("Content-Length");
    const size_t codings = req.get_header_value_count("Transfer-Encoding");
    const std::string len = req.get_header_value("Content-Length");
    if (lengths > 1) return refuse("bad_framing", "more than one Content-Length header");
    if (lengths == 1 && (len.empty() || len.size() > 18 ||
                         len.find_first_not_of("0123456789") != std::string::npos))
      return refuse("bad_framing", "Content-Length must be a decimal number of bytes");
    if (codings > 0 && lengths > 0)
      return refuse("bad_framing", "both Content-Length and Transfer-Encoding given");
    // httplib reads a body for these methods only; for the others (GET, HEAD,
    // OPTIONS, ...) a body would be left unread: it is refused, not ignored
    const bool reads_body = req.method == "POST" || req.method == "PUT" || req.method == "PATCH" ||
                            req.method == "DELETE" || req.method == "PRI";
    if (!reads_body && (codings > 0 || (lengths == 1 && std::stoull(len) != 0)))
      return refuse("body_on_get", "a " + req.method + " request must not carry a body");
    // a body comes with its length. httplib reads a body framed by nothing
    // until the connection closes (RFC 9112: there is none), and applies no
    // payload limit to a chunked one; browsers send Content-Length anyway
    // a DELETE without framing has no body (curl and httplib's client send
    // none): it is read as empty instead of until the connection closes.
    // httplib hands this handler its own, non-const request
    if (req.method == "DELETE" && lengths == 0 && codings == 0) {
      const_cast<httplib::Request&>(req).set_header("Content-Length", "0");
      return httplib::Server::HandlerResponse::Unhandled;
    }
    if (reads_body && (lengths == 0 || codings > 0)) {
      set_error(res, 411, "length_required",
                "a " + req.method + " request needs Content-Length (0 for no body)" +
                    (codings > 0 ? "; chunked bodies are not accepted" : ""));
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  static_files();
  routes();
}

Server::~Server() {
  stop();
}

int Server::bind() {
  if (options_.port == 0) {
    port_ = http_->bind_to_any_port(options_.host);
  } else {
    port_ = http_->bind_to_port(options_.host, options_.port) ? options_.port : -1;
  }
  // 0.11.4 listens with a backlog of 5: a burst of viewers would be refused
  if (port_ > 0 && !http_->set_backlog(options_.listen_backlog))
    port_ = -1;
  return port_;
}

void Server::listen() {
  http_->listen_after_bind();
}

void Server::stop() {
  if (stopping_.exchange(true)) return;
  // streams poll their hubs every kStreamPoll and see the hubs closed
  runtime_.frames().close();
  runtime_.events().close();
  rooms_->end_streams();
  http_->stop();
  if (exports_) exports_->shutdown();  // the running export's child is stopped, its .part removed
}

void Server::static_files() {
  // a fixed table of the UI's files, made once: a request names an entry or
  // gets 404; no path ever reaches the file system, so no traversal, no listing
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(options_.ui_dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (!std::regex_match(name, std::regex("[A-Za-z0-9_-]+\\.[a-z]+"))) continue;
    const char* mime = mime_of(entry.path().extension().string());
    if (!mime) continue;
    files_["/" + name] = {entry.path().string(), mime};
  }
  if (files_.count("/index.html")) {
    files_["/"] = files_["/index.html"];
    // a room's page is the same page; it finds its room in its own URL
    const auto index = files_["/index.html"];
    http_->Get(R"(/rooms/([^/]+)/?)", [index](const httplib::Request& req, httplib::Response& res) {
      if (!Rooms::valid_id(req.matches[1]))
        return set_error(res, 400, "bad_room_id", "not a room id: " + std::string(req.matches[1]));
      if (req.path.back() != '/') {  // relative URLs need the slash
        res.status = 301;
        res.set_header("Location", req.path + "/");
        return;
      }
      std::ifstream in(index.first, std::ios::binary);
      if (!in) return set_error(res, 404, "not_found", "file not found");
      std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      res.set_content(body, index.second.c_str());
      res.set_header("Cache-Control", "no-cache");
    });
  }
  for (const auto& [url, file] : files_) {
    const std::string path = file.first, mime = file.second;
    http_->Get(path_regex(url), [path, mime](const httplib::Request&, httplib::Response& res) {
      std::ifstream in(path, std::ios::binary);
      if (!in) return set_error(res, 404, "not_found", "file not found");
      std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      res.set_content(body, mime.c_str());
      res.set_header("Cache-Control", "no-cache");
    });
  }
}

int Server::connections() const { return http_->connections(); }

uint64_t Server::refused_connections() const { return http_->refused_connections(); }

bool Server::take_stream(std::atomic<int>& server_count, int server_max, std::atomic<int>& room_count,
                         int room_max, const char* code, const char* what, httplib::Response& res) {
  if (server_count.fetch_add(1) >= server_max) {
    server_count.fetch_sub(1);
    res.set_header("Retry-After", "10");
    set_error(res, 503, code,
              "this server has " + std::to_string(server_max) + " " + what + " open, its most; try again later");
    return false;
  }
  if (room_count.fetch_add(1) >= room_max) {
    room_count.fetch_sub(1);
    server_count.fetch_sub(1);
    res.set_header("Retry-After", "10");
    set_error(res, 503, code,
              "this room has " + std::to_string(room_max) + " " + what + " open, its most; try again later");
    return false;
  }
  return true;
}

void Server::stream_routes() {
  Router& r = *router_;
  r.room_get(
      "/stream.mjpg",
      {{"summary", "The live picture as a multipart MJPEG stream"},
       {"description",
        "Each part carries X-Frame-Id: a click on it may name that frame (select, pick) to be read with the "
        "camera and state it showed. With viewer, the picture is that viewer's (its camera); width and height "
        "ask for a size, rounded to 16 px within 160..1920 x 160..1080 and at most 1280x720 pixels."},
       {"parameters",
        {query_param("viewer", "a viewer id (POST api/viewers)", {{"type", "string"}}),
         query_param("width", "pixels", {{"type", "integer"}}),
         query_param("height", "pixels", {{"type", "integer"}})}},
       {"responses",
        {{"200",
          {{"description", "multipart/x-mixed-replace JPEG frames"},
           {"content", {{"multipart/x-mixed-replace", {{"schema", {{"type", "string"}, {"format", "binary"}}}}}}}}},
         {"400", error_response("a size that is not a number")},
         {"404", error_response("no such viewer (unknown_viewer)")},
         {"503", error_response("too many streams open (too_many_streams), with Retry-After")}}}},
      [this](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
        const std::string viewer = req.has_param("viewer") ? req.get_param_value("viewer") : "";
        if (!viewer.empty() && !room->viewers().contains(viewer))
          return set_error(res, 404, "unknown_viewer",
                           "no viewer '" + viewer + "' in this room (POST api/viewers makes one)");
        StreamSize size{room->options().stream_width, room->options().stream_height};
        if (req.has_param("width") || req.has_param("height")) {
          int w = size.width, h = size.height;
          if (req.has_param("width")) {
            const auto v = read_query_number(req, "width", 1, 100000, res);
            if (!v) return;
            w = static_cast<int>(*v);
          }
          if (req.has_param("height")) {
            const auto v = read_query_number(req, "height", 1, 100000, res);
            if (!v) return;
            h = static_cast<int>(*v);
          }
          size = stream_size(w, h);
        }
        if (!take_stream(pictures_, options_.max_pictures, room->presence().pictures, options_.max_room_pictures,
                         "too_many_streams", "picture streams", res))
          return;
        const auto slot = room->open_stream(viewer, size);
        auto last = std::make_shared<uint64_t>(0);
        res.set_header("Cache-Control", "no-cache, no-store");
        res.set_chunked_content_provider(
            "multipart/x-mixed-replace; boundary=frame",
            [room, slot, last](size_t, httplib::DataSink& sink) {
              try {
                if (room->frames().closed()) return false;
                if (*last == 0 && !sink.write("--frame\r\n", 9)) return false;
                const auto frame = slot->hub.wait_newer(*last, kStreamPoll);
                if (!frame) return !room->frames().closed();
                *last = frame->seq;
                const std::string head = "Content-Type: image/jpeg\r\nContent-Length: " +
                                         std::to_string(frame->jpeg.size()) +
                                         "\r\nX-Frame-Id: " + std::to_string(frame->seq) + "\r\n\r\n";
                // the boundary goes right after the JPEG: the browser shows the
                // frame at once instead of waiting for the next part to begin
                return sink.write(head.data(), head.size()) &&
                       sink.write(reinterpret_cast<const char*>(frame->jpeg.data()), frame->jpeg.size()) &&
                       sink.write("\r\n--frame\r\n", 11);
              } catch (...) {
                return false;
              }
            },
            [this, room, slot](bool) {
              room->close_stream(slot);
              room->presence().pictures.fetch_sub(1);
              room->presence().touch();
              pictures_.fetch_sub(1);
            });
      });

  r.room_get(
      "/api/events",
      {{"summary", "Server-sent events: state changes, phases, turn results"},
       {"responses",
        {{"200",
          {{"description", "text/event-stream"},
           {"content", {{"text/event-stream", {{"schema", {{"type", "string"}}}}}}}}},
         {"503", error_response("too many event streams open (too_many_events), with Retry-After")}}}},
      [this](const std::shared_ptr<GameRuntime>& room, const httplib::Request&, httplib::Response& res) {
        if (!take_stream(events_, options_.max_events, room->presence().events, options_.max_room_events,
                         "too_many_events", "event streams", res))
          return;
        auto last = std::make_shared<uint64_t>(room->events().last_seq());
        auto idle = std::make_shared<int>(0);
        res.set_header("Cache-Control", "no-cache");
        // nginx passes it on unbuffered (deploy/nginx/)
        res.set_header("X-Accel-Buffering", "no");
        res.set_chunked_content_provider(
            "text/event-stream",
            [room, last, idle](size_t, httplib::DataSink& sink) {
              try {
                if (room->events().closed()) return false;
                const auto events = room->events().wait_after(*last, kStreamPoll);
                if (events.empty()) {
                  // a comment now and then finds out whether the client is gone
                  if (++*idle % 50 == 0) return sink.write(": ping\n\n", 8);
                  return !room->events().closed();
                }
                for (const Event& e : events) {
                  *last = e.seq;
                  const std::string msg =
                      "id: " + std::to_string(e.seq) + "\nevent: " + e.type + "\ndata: " + e.data + "\n\n";
                  if (!sink.write(msg.data(), msg.size())) return false;
                }
                return true;
              } catch (...) {
                return false;
              }
            },
            [this, room](bool) {
              room->presence().events.fetch_sub(1);
              room->presence().touch();
              events_.fetch_sub(1);
            });
      });
}

void Server::room_routes() {
  Router& r = *router_;
  const json room_schema = {{"type", "object"},
                            {"properties",
                             {{"id", {{"type", "string"}}},
                              {"name", {{"type", "string"}}},
                              {"url", {{"type", "string"}}},
                              {"node", {{"type", "string"}}},
                              {"mode", {{"type", "string"}}},
                              {"levels", {{"type", "integer"}}},
                              {"seed", {{"type", "integer"}}},
                              {"turn", {{"type", "integer"}}},
                              {"viewers", {{"type", "integer"}}},
                              {"pictures", {{"type", "integer"}}},
                              {"events", {{"type", "integer"}}},
                              {"idle_s", {{"type", "number"}}}}}};
  r.get("/api/rooms",
        {{"summary", "The rooms of this server (each one game), the default room first"},
         {"responses", {{"200", json_response("{node, max_rooms, rooms: [...]}")}}}},
        [this](const httplib::Request&, httplib::Response& res) { set_json(res, 200, rooms_->list()); });

  r.post("/api/rooms",
         {{"summary", "Open a new room: a game of its own, at /rooms/{id}/"},
          {"requestBody",
           json_body({{"type", "object"},
                      {"properties",
                       {{"name", {{"type", "string"}, {"maxLength", 60}}},
                        {"mode", {{"type", "string"}}},
                        {"autoplay", {{"type", "string"}, {"enum", {"honest", "lookahead"}}}},
                        {"levels", {{"type", "integer"}, {"minimum", 1}}},
                        {"seed", {{"type", "integer"}, {"minimum", 0}}}}}},
                     false)},
          {"responses",
           {{"201", json_response("{room: {...}}", {{"type", "object"}, {"properties", {{"room", room_schema}}}})},
            {"400", error_response("malformed request (the message names the field)")},
            {"422", error_response("an unknown mode, or a game that cannot be made")},
            {"503", error_response("the server holds as many rooms as it may (too_many_rooms), with Retry-After")}}}},
         [this](const httplib::Request& req, httplib::Response& res) {
           json body = json::object();
           if (!req.body.empty() && !parse_body(req, res, body)) return;
           RoomRequest q;
           if (body.contains("name")) {
             if (!body["name"].is_string() || body["name"].get<std::string>().size() > 60)
               return set_error(res, 400, "bad_request", "name: a string of at most 60 characters");
             q.name = body["name"];
             for (const char c : q.name)
               if (static_cast<unsigned char>(c) < 0x20)
                 return set_error(res, 400, "bad_request", "name: no control characters");
           }
           if (body.contains("levels")) {
             const auto v = read_int(body, "levels", 1, runtime_.scene().max_levels, res);
             if (!v) return;
             q.levels = static_cast<int>(*v);
           }
           if (body.contains("seed")) {
             const auto v = read_int(body, "seed", 0, 1LL << 53, res);
             if (!v) return;
             q.seed = static_cast<uint64_t>(*v);
           }
           if (body.contains("mode")) {
             if (!body["mode"].is_string()) return set_error(res, 400, "bad_request", "mode: expected a string");
             const auto m = game::mode_from_string(body["mode"]);
             if (!m) return set_error(res, 422, "bad_mode", "mode: unknown mode '" + body["mode"].get<std::string>() + "'");
             q.mode = *m;
           }
           if (body.contains("autoplay")) {
             if (!body["autoplay"].is_string() || (body["autoplay"] != "honest" && body["autoplay"] != "lookahead"))
               return set_error(res, 422, "bad_autoplay", "autoplay: honest or lookahead");
             if (q.mode.value_or(game::Mode::kOnePlayer) != game::Mode::kAutoplay)
               return set_error(res, 422, "bad_autoplay", "autoplay: only for a room of mode autoplay");
             q.lookahead = body["autoplay"] == "lookahead";
           }
           const auto made = rooms_->create(q);
           if (const auto* refusal = std::get_if<RoomRefusal>(&made)) {
             if (refusal->status == 503) res.set_header("Retry-After", "60");
             return set_error(res, refusal->status, refusal->code, refusal->message);
           }
           const std::string id = std::get<std::string>(made);
           res.set_header("Location", "/rooms/" + id + "/");
           set_json(res, 201, {{"room", rooms_->describe(id).value_or(json{{"id", id}})}});
         });

  r.get("/api/rooms/{room}",
        {{"summary", "One room"},
         {"responses",
          {{"200", json_response("the room", room_schema)},
           {"400", error_response("not a room id (bad_room_id)")},
           {"404", error_response("no such room (unknown_room)")}}}},
        [this](const httplib::Request& req, httplib::Response& res) {
          const std::string id = req.matches[1];
          if (!Rooms::valid_id(id)) return set_error(res, 400, "bad_room_id", "not a room id: '" + id + "'");
          const auto room = rooms_->describe(id);
          if (!room) return set_error(res, 404, "unknown_room", "no room '" + id + "' on this server");
          set_json(res, 200, *room);
        });

  r.del("/api/rooms/{room}",
        {{"summary", "Close a room (its session file stays)"},
         {"responses",
          {{"200", json_response("{closed: id}")},
           {"400", error_response("not a room id (bad_room_id)")},
           {"404", error_response("no such room (unknown_room)")},
           {"409", error_response("the default room cannot be closed")}}}},
        [this](const httplib::Request& req, httplib::Response& res) {
          const std::string id = req.matches[1];
          if (!Rooms::valid_id(id)) return set_error(res, 400, "bad_room_id", "not a room id: '" + id + "'");
          if (id == kDefaultRoom)
            return set_error(res, 409, "default_room", "the default room stays open as long as the server runs");
          if (!rooms_->close(id)) return set_error(res, 404, "unknown_room", "no room '" + id + "' on this server");
          set_json(res, 200, {{"closed", id}});
        });
}

void Server::routes() {
  Router& r = *router_;
  const json e400 = error_response("malformed request (the message names the field)");
  router_->set_rooms([this](const std::string& id, httplib::Response& res) -> std::shared_ptr<GameRuntime> {
    if (!Rooms::valid_id(id)) {
      set_error(res, 400, "bad_room_id", "not a room id: '" + id + "' (a-z, 0-9 and '-', at most 40)");
      return nullptr;
    }
    auto room = rooms_->find(id);
    if (!room) {
      set_error(res, 404, "unknown_room", "no room '" + id + "' on this server (it may have closed: GET /api/rooms)");
      return nullptr;
    }
    room->presence().touch();
    return room;
  });

  register_game_routes(r);  // state, select, pick, new game, camera, viewers (web/game_routes.cpp)
  stream_routes();
  room_routes();

  auto frame_handler = [](bool png) {
    return [png](const std::shared_ptr<GameRuntime>& room, const httplib::Request& req, httplib::Response& res) {
      GameRuntime& rt = *room;
      OrbitView v = rt.view();
      int width = rt.options().stream_width, height = rt.options().stream_height;
      if (req.has_param("width")) {
        const auto w = read_query_number(req, "width", 16, kMaxFrameSide, res);
        if (!w) return;
        width = static_cast<int>(*w);
      }
      if (req.has_param("height")) {
        const auto h = read_query_number(req, "height", 16, kMaxFrameSide, res);
        if (!h) return;
        height = static_cast<int>(*h);
      }
      if (!read_view_query(req, v, res)) return;
      auto picture = rt.render_once(v, width, height);
      if (picture.wait_for(kRenderWait) != std::future_status::ready)
        return set_error(res, 503, "render_unavailable",
                         "no picture within " + std::to_string(kRenderWait.count()) +
                             " s: the renderer is stuck or gone");
      Image img;
      try {
        img = picture.get();
      } catch (const RenderUnavailable& e) {
        return set_error(res, 503, "render_unavailable", e.what());
      }
      if (png) {
        const auto bytes = encode_png(img);
        res.set_content(std::string(bytes.begin(), bytes.end()), "image/png");
      } else {
        const auto bytes = encode_jpeg(img);
        res.set_content(std::string(bytes.begin(), bytes.end()), "image/jpeg");
      }
    };
  };
  auto frame_doc = [&e400](const std::string& mime) {
    return json{
        {"summary", "One picture of the scene now (" + mime + ")"},
        {"parameters",
         {query_param("width", "pixels, 16 to 2048", {{"type", "integer"}}),
          query_param("height", "pixels, 16 to 2048", {{"type", "integer"}}),
          query_param("azimuth", "rad", {{"type", "number"}}),
          query_param("elevation", "rad", {{"type", "number"}}),
          query_param("distance", "m", {{"type", "number"}})}},
        {"responses",
         {{"200",
           {{"description", "the picture"},
            {"content", {{mime, {{"schema", {{"type", "string"}, {"format", "binary"}}}}}}}}},
          {"400", e400},
          {"503", error_response("no render thread runs, or none answered in time")}}}};
  };
  r.room_get("/frame.jpg", frame_doc("image/jpeg"), frame_handler(false));
  r.room_get("/frame.png", frame_doc("image/png"), frame_handler(true));

  r.get("/api/sessions",
        {{"summary", "The recorded sessions, newest first"},
         {"responses", {{"200", json_response("{sessions: [{id, bytes, modified, live}]}")}}}},
        [this](const httplib::Request&, httplib::Response& res) {
          set_json(res, 200,
                   {{"sessions", list_sessions(runtime_.options().sessions_dir, rooms_->live_sessions())}});
        });

  r.get("/api/sessions/{id}",
        {{"summary", "One recorded session (JSON Lines), streamed"},
         {"responses",
          {{"200",
            {{"description", "the session file"},
             {"content", {{"application/x-ndjson", {{"schema", {{"type", "string"}}}}}}}}},
           {"404", error_response("no such session")}}}},
        [this](const httplib::Request& req, httplib::Response& res) {
          const std::string id = req.matches[1];
          const auto path = session_path(runtime_.options().sessions_dir, id);
          if (!path) return set_error(res, 404, "unknown_session", "no session '" + id + "'");
          if (!send_file(res, *path, "application/x-ndjson", id))
            return set_error(res, 404, "unknown_session", "no session '" + id + "'");
        });

  register_lab_routes(r);  // lab mode, /api/ik, /api/plan (web/lab_routes.cpp)

  // video exports of recorded sessions, run by a child jenga (web/export_routes.cpp)
  ExportJobsOptions xo;
  xo.sessions_dir = runtime_.options().sessions_dir;
  xo.executable = options_.jenga_executable;
  exports_ = std::make_unique<ExportJobs>(xo);
  register_export_routes(r, *exports_, *rooms_);

  // the document of every route above (and of itself), from the same table
  r.get("/api/openapi.json",
        {{"summary", "This API as an OpenAPI 3 document"},
         {"responses", {{"200", json_response("the document")}}}},
        [this](const httplib::Request&, httplib::Response& res) {
          set_json(res, 200, router_->openapi());
        });
}

}  // namespace jenga::web
