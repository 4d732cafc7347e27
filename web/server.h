// The HTTP server (cpp-httplib 0.11.4, Debian's compiled library: its
// #define knobs do nothing, so everything is set at run time). Hardened as
// DESIGN.md asks: its own task queue sized for a capped number of streams
// plus headroom for REST, 503 with a JSON error past the cap, a payload
// limit, no body on GET, an exception handler, providers that catch and
// return sink.write's result, stop() within a second, static files from the
// UI folder only. Handlers parse, validate, read a snapshot or enqueue a
// command, and answer JSON; no physics, no planning in a handler.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "web/export_jobs.h"
#include "web/http_transport.h"
#include "web/rooms.h"
#include "web/routes.h"
#include "web/runtime.h"


namespace jenga::web {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                 // 0: any free port (tests)
  std::string ui_dir;              // empty: the source tree's web/ui
  // streams, budgeted apart: a tab holds one of each (its picture and its
  // events); a room may hold a share of the server's
  int max_pictures = 96;           // MJPEG streams, all rooms
  int max_room_pictures = 32;      // MJPEG streams of one room
  int max_events = 96;             // event streams, all rooms
  int max_room_events = 32;        // event streams of one room
  int rest_threads = 16;           // workers beyond the streams, for REST
  size_t max_payload = 64 * 1024;  // bytes of a request body
  int listen_backlog = 512;        // pending connections the kernel queues (httplib's is 5)
  ConnectionLimits connections;    // slow and hostile clients (web/http_transport.h)
  RoomsOptions rooms;              // how many, their ids' node, when idle ones close
  std::string jenga_executable;    // runs the export jobs (jenga serve: itself); empty: exports answer 503
};

class Server {
 public:
  // `runtime` is the default room ("main"); the server makes the others
  Server(GameRuntime& runtime, const ServerOptions& options);
  ~Server();

  // binds; returns the port (the chosen one when options.port is 0), or -1
  int bind();
  // serves until stop(); call after bind()
  void listen();
  // stops listening and ends every stream; returns within a second
  void stop();
  int port() const { return port_; }
  int active_streams() const { return pictures_.load() + events_.load(); }
  int active_pictures() const { return pictures_.load(); }
  int active_events() const { return events_.load(); }
  Rooms& rooms() { return *rooms_; }
  // open connections, and connections refused for their address's cap
  int connections() const;
  uint64_t refused_connections() const;
  // every API route with its OpenAPI operation (what /api/openapi.json serves)
  const Router& router() const { return *router_; }

 private:
  void routes();
  void room_routes();
  void stream_routes();
  void static_files();
  // a stream slot of `kind` in `room`, or false after writing the 503
  bool take_stream(std::atomic<int>& server_count, int server_max, std::atomic<int>& room_count, int room_max,
                   const char* code, const char* what, httplib::Response& res);

  GameRuntime& runtime_;
  ServerOptions options_;
  std::unique_ptr<HardenedHttp> http_;
  std::unique_ptr<Rooms> rooms_;
  std::unique_ptr<Router> router_;
  std::unique_ptr<ExportJobs> exports_;  // video exports; stopped with the server
  std::map<std::string, std::pair<std::string, std::string>> files_;  // url -> (path, mime)
  std::atomic<int> pictures_{0}, events_{0};
  std::atomic<bool> stopping_{false};
  int port_ = -1;
};

}  // namespace jenga::web
