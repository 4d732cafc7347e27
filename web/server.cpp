#include "web/server.h"

#include <httplib.h>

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
      router_(std::make_unique<Router>(*http_)) {
  if (options_.ui_dir.empty()) options_.ui_dir = JENGA_UI_DIR;
  const size_t workers = static_cast<size_t>(options_.max_streams + options_.rest_threads);
  http_->new_task_queue = [workers] { return new httplib::ThreadPool(workers); };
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
  if (port_ > 0 && !static_cast<HardenedHttp&>(*http_).set_backlog(options_.listen_backlog))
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
  if (files_.count("/index.html")) files_["/"] = files_["/index.html"];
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

void Server::routes() {
  GameRuntime& rt = runtime_;

  Router& r = *router_;
  const json e400 = error_response("malformed request (the message names the field)");

  register_game_routes(r, rt);  // state, select, pick, new game, camera (web/game_routes.cpp)

  r.get("/stream.mjpg",
        {{"summary", "The live picture as a multipart MJPEG stream"},
         {"responses",
          {{"200",
            {{"description", "multipart/x-mixed-replace JPEG frames"},
             {"content",
              {{"multipart/x-mixed-replace",
                {{"schema", {{"type", "string"}, {"format", "binary"}}}}}}}}},
           {"503", error_response("too many streams open")}}}},
        [this, &rt](const httplib::Request&, httplib::Response& res) {
          if (streams_.fetch_add(1) >= options_.max_streams) {
            streams_.fetch_sub(1);
            return set_error(res, 503, "too_many_streams",
                             "at most " + std::to_string(options_.max_streams) +
                                 " streams at once; try again later");
          }
          rt.frames().add_viewer();
          auto last = std::make_shared<uint64_t>(0);
          res.set_header("Cache-Control", "no-cache, no-store");
          res.set_chunked_content_provider(
              "multipart/x-mixed-replace; boundary=frame",
              [&rt, last](size_t, httplib::DataSink& sink) {
                try {
                  if (rt.frames().closed()) return false;
                  if (*last == 0 && !sink.write("--frame\r\n", 9)) return false;
                  const auto frame = rt.frames().wait_newer(*last, kStreamPoll);
                  if (!frame) return !rt.frames().closed();
                  *last = frame->seq;
                  const std::string head = "Content-Type: image/jpeg\r\nContent-Length: " +
                                           std::to_string(frame->jpeg.size()) + "\r\n\r\n";
                  // the boundary goes right after the JPEG: the browser shows the
                  // frame at once instead of waiting for the next part to begin
                  return sink.write(head.data(), head.size()) &&
                         sink.write(reinterpret_cast<const char*>(frame->jpeg.data()),
                                    frame->jpeg.size()) &&
                         sink.write("\r\n--frame\r\n", 11);
                } catch (...) {
                  return false;
                }
              },
              [this, &rt](bool) {
                rt.frames().remove_viewer();
                streams_.fetch_sub(1);
              });
        });

  r.get("/api/events",
        {{"summary", "Server-sent events: state changes, phases, turn results"},
         {"responses",
          {{"200",
            {{"description", "text/event-stream"},
             {"content", {{"text/event-stream", {{"schema", {{"type", "string"}}}}}}}}},
           {"503", error_response("too many streams open")}}}},
        [this, &rt](const httplib::Request&, httplib::Response& res) {
          if (streams_.fetch_add(1) >= options_.max_streams) {
            streams_.fetch_sub(1);
            return set_error(
                res, 503, "too_many_streams",
                "at most " + std::to_string(options_.max_streams) + " streams at once");
          }
          auto last = std::make_shared<uint64_t>(rt.events().last_seq());
          auto idle = std::make_shared<int>(0);
          res.set_header("Cache-Control", "no-cache");
          res.set_chunked_content_provider(
              "text/event-stream",
              [&rt, last, idle](size_t, httplib::DataSink& sink) {
                try {
                  if (rt.events().closed()) return false;
                  const auto events = rt.events().wait_after(*last, kStreamPoll);
                  if (events.empty()) {
                    // a comment now and then finds out whether the client is gone
                    if (++*idle % 50 == 0) return sink.write(": ping\n\n", 8);
                    return !rt.events().closed();
                  }
                  for (const Event& e : events) {
                    *last = e.seq;
                    const std::string msg = "id: " + std::to_string(e.seq) + "\nevent: " + e.type +
                                            "\ndata: " + e.data + "\n\n";
                    if (!sink.write(msg.data(), msg.size())) return false;
                  }
                  return true;
                } catch (...) {
                  return false;
                }
              },
              [this](bool) { streams_.fetch_sub(1); });
        });

  auto frame_handler = [&rt](bool png) {
    return [&rt, png](const httplib::Request& req, httplib::Response& res) {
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
  r.get("/frame.jpg", frame_doc("image/jpeg"), frame_handler(false));
  r.get("/frame.png", frame_doc("image/png"), frame_handler(true));

  r.get("/api/sessions",
        {{"summary", "The recorded sessions, newest first"},
         {"responses", {{"200", json_response("{sessions: [{id, bytes, modified, live}]}")}}}},
        [&rt](const httplib::Request&, httplib::Response& res) {
          set_json(
              res, 200,
              {{"sessions", list_sessions(rt.options().sessions_dir, rt.published()->session_id)}});
        });

  r.get("/api/sessions/{id}",
        {{"summary", "One recorded session (JSON Lines), streamed"},
         {"responses",
          {{"200",
            {{"description", "the session file"},
             {"content", {{"application/x-ndjson", {{"schema", {{"type", "string"}}}}}}}}},
           {"404", error_response("no such session")}}}},
        [&rt](const httplib::Request& req, httplib::Response& res) {
          const std::string id = req.matches[1];
          const auto path = session_path(rt.options().sessions_dir, id);
          if (!path) return set_error(res, 404, "unknown_session", "no session '" + id + "'");
          if (!send_file(res, *path, "application/x-ndjson", id))
            return set_error(res, 404, "unknown_session", "no session '" + id + "'");
        });

  register_lab_routes(r, rt);  // lab mode, /api/ik, /api/plan (web/lab_routes.cpp)

  // video exports of recorded sessions, run by a child jenga (web/export_routes.cpp)
  ExportJobsOptions xo;
  xo.sessions_dir = rt.options().sessions_dir;
  xo.executable = options_.jenga_executable;
  exports_ = std::make_unique<ExportJobs>(xo);
  register_export_routes(r, *exports_, rt);

  // the document of every route above (and of itself), from the same table
  r.get("/api/openapi.json",
        {{"summary", "This API as an OpenAPI 3 document"},
         {"responses", {{"200", json_response("the document")}}}},
        [this](const httplib::Request&, httplib::Response& res) {
          set_json(res, 200, router_->openapi());
        });
}

}  // namespace jenga::web
