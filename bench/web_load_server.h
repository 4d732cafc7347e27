// What the web load benchmark's parts share (bench/web_load_bench.cpp): its
// arguments, a server with its default room as `jenga serve` makes it (port
// 0, the product's defaults), and side-by-side tables.
#pragma once

// the project's headers (Eigen) before httplib's, whose system headers leave
// macros that break Eigen's
// clang-format off
#include "robots/model_io.h"
#include "web/server.h"

#include <httplib.h>
// clang-format on

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace jenga::bench {

struct Args {
  double duration = 40;  // s measured per load run
  double warmup = 5;     // s before measuring: rooms made, tabs connected, first frames
  int rooms = 3;
  double rest_rate = 10;  // GET api/state a second, per room (run 1)
  int tabs = 16;          // run 2
  // what the page asks in a 1280x760 window at device pixel ratio 1: its
  // picture's box (web/ui/view.js), served at 944x768 (rounded to 16 px)
  int width = 940, height = 760;
  int half_open = 300;
  double flood = 10;  // s of the sustained half-open flood
  int room_cycles = 200, cycles = 200;
  int levels = 18;
  uint64_t seed = 1;
  std::string only = "1234";
};

inline std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}
inline std::string fmt(const char* f, double a, double b) {
  char s[96];
  std::snprintf(s, sizeof s, f, a, b);
  return s;
}
inline const char* yes(bool ok) {
  return ok ? "yes" : "NO";
}

inline std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

// rows of cells, printed with each column as wide as its widest cell
using Table = std::vector<std::vector<std::string>>;
inline void print_table(const Table& t) {
  std::vector<size_t> w;
  for (const auto& row : t)
    for (size_t i = 0; i < row.size(); ++i) {
      if (w.size() <= i) w.push_back(0);
      w[i] = std::max(w[i], row[i].size());
    }
  for (const auto& row : t) {
    std::string line;
    for (size_t i = 0; i < row.size(); ++i)
      line += (i ? " | " : "  ") + row[i] + std::string(w[i] - row[i].size(), ' ');
    while (!line.empty() && line.back() == ' ') line.pop_back();
    std::printf("%s\n", line.c_str());
  }
}

// a server on port 0 with its default room, as `jenga serve` makes it
struct Harness {
  std::unique_ptr<web::GameRuntime> runtime;
  std::unique_ptr<web::Server> server;
  std::thread listener;

  Harness(const Args& args, const std::string& sessions) {
    web::RuntimeOptions ro;
    ro.levels = args.levels;
    ro.seed = args.seed;
    ro.mode = game::Mode::kAutoplay;
    ro.sessions_dir = sessions;
    runtime = std::make_unique<web::GameRuntime>(default_arm_model(), default_scene_def(), ro);
    web::ServerOptions so;
    so.port = 0;
    server = std::make_unique<web::Server>(*runtime, so);
    if (server->bind() <= 0) throw std::runtime_error("bind failed");
    runtime->start();
    listener = std::thread([this] { server->listen(); });
    httplib::Client c("127.0.0.1", port());
    while (!c.Get("/api/state")) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ~Harness() {
    server->stop();
    listener.join();
    runtime->stop();
  }
  int port() const { return server->port(); }
  // a new autoplay room by POST /api/rooms; its id, "" if refused
  std::string create_room(const nlohmann::json& body) {
    httplib::Client c("127.0.0.1", port());
    c.set_read_timeout(60, 0);
    c.set_tcp_nodelay(true);
    auto r = c.Post("/api/rooms", body.dump(), "application/json");
    if (!r || r->status != 201) return "";
    return nlohmann::json::parse(r->body)["room"]["id"];
  }
  bool close_room(const std::string& id) {
    httplib::Client c("127.0.0.1", port());
    c.set_read_timeout(60, 0);
    auto r = c.Delete(("/api/rooms/" + id).c_str());
    return r && r->status == 200;
  }
};

}  // namespace jenga::bench
