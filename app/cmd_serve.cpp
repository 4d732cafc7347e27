// jenga serve: the browser game on http://127.0.0.1:8080.
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <functional>
#include <iostream>
#include <memory>
#include <thread>

#include "app/command.h"
#include "robots/model_io.h"
#include "web/server.h"

namespace jenga::app {

namespace {

struct ServeArgs {
  std::string host = "127.0.0.1";
  int port = 8080;
  int levels = 18;
  uint64_t seed = 1;
  std::string mode = "one-player";
  std::string autoplay_mode = "honest";
  int hint_threads = 2;
  std::string hint_priority = "idle";
  std::string sessions = "sessions";
  std::string ui;
  int width = 960, height = 540;
  std::string node = "local";
  int max_rooms = 8;
  int room_idle = 600;
  int max_pictures = 96, max_room_pictures = 32, max_events = 96, max_room_events = 32;
  int rest_threads = 16;
  int per_address = 128;
  double request_deadline = 3.0;
};

// Ctrl-C and SIGTERM stop the server from a thread of their own, not from a
// signal handler: Server::stop() takes locks and joins, none of which is
// async-signal-safe. The signals are blocked first, before any other thread
// exists, so every thread inherits the mask and only sigwait() receives them.
sigset_t block_stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

// waits in sigwait() for one of `set` and then runs `on_signal` on its thread
class SignalStopper {
 public:
  SignalStopper(const sigset_t& set, std::function<void()> on_signal)
      : set_(set), thread_([this, f = std::move(on_signal)] {
          int sig = 0;
          while (sigwait(&set_, &sig) != 0) {
          }
          fired_ = true;
          if (!done_) f();
        }) {}
  ~SignalStopper() {
    done_ = true;
    // no signal came (the server ended otherwise): wake sigwait with one the
    // thread now ignores; it stays blocked, so nothing else sees it
    if (!fired_) pthread_kill(thread_.native_handle(), SIGTERM);
    thread_.join();
  }
  SignalStopper(const SignalStopper&) = delete;
  SignalStopper& operator=(const SignalStopper&) = delete;

 private:
  sigset_t set_;
  std::atomic<bool> fired_{false}, done_{false};
  std::thread thread_;
};

std::function<int()> setup_serve(CLI::App& cmd) {
  auto a = std::make_shared<ServeArgs>();
  cmd.add_option("--host", a->host, "address to bind")->capture_default_str();
  cmd.add_option("--port", a->port, "port to listen on (0: any free port, printed)")->capture_default_str()->check(CLI::Range(0, 65535));
  cmd.add_option("--levels", a->levels, "tower levels of the first game")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd.add_option("--seed", a->seed, "seed of the first game")->capture_default_str();
  cmd.add_option("--mode", a->mode, "one-player, two-player or autoplay")
      ->check(CLI::IsMember({"one-player", "two-player", "autoplay"}))
      ->capture_default_str();
  cmd.add_option("--autoplay-mode", a->autoplay_mode,
                 "autoplay: honest (the robots' own careful choice) or lookahead (each choice from the hints)")
      ->check(CLI::IsMember({"honest", "lookahead"}))
      ->capture_default_str();
  cmd.add_option("--hint-threads", a->hint_threads, "the hints' forks at once, per room")
      ->capture_default_str()->check(CLI::Range(1, 16));
  cmd.add_option("--hint-priority", a->hint_priority,
                 "idle: the hints' forks take only CPU time nothing else wants (the live games first); normal: "
                 "as the server's other threads (a machine that does nothing else)")
      ->check(CLI::IsMember({"idle", "normal"}))
      ->capture_default_str();
  cmd.add_option("--sessions", a->sessions, "folder for the session recordings")->capture_default_str();
  cmd.add_option("--ui", a->ui, "folder of the browser UI (default: the source tree's web/ui)");
  cmd.add_option("--stream-size", [a](const std::vector<std::string>& v) {
    const auto x = v[0].find('x');
    if (x == std::string::npos) return false;
    a->width = std::stoi(v[0].substr(0, x));
    a->height = std::stoi(v[0].substr(x + 1));
    return a->width >= 64 && a->height >= 64 && a->width <= 2048 && a->height <= 2048;
  }, "size of the live stream, WxH (default 960x540)");
  cmd.add_option("--node", a->node, "this server's name in the ids of its rooms (behind a proxy: one per server)")
      ->capture_default_str();
  cmd.add_option("--max-rooms", a->max_rooms, "rooms at once, the default room included")
      ->capture_default_str()->check(CLI::Range(1, 256));
  cmd.add_option("--room-idle", a->room_idle, "s: a room nobody watches or uses is closed after this")
      ->capture_default_str()->check(CLI::Range(10, 7 * 24 * 3600));
  cmd.add_option("--max-pictures", a->max_pictures, "picture streams (MJPEG) of the whole server")
      ->capture_default_str()->check(CLI::Range(1, 1024));
  cmd.add_option("--max-room-pictures", a->max_room_pictures, "picture streams of one room")
      ->capture_default_str()->check(CLI::Range(1, 1024));
  cmd.add_option("--max-events", a->max_events, "event streams (SSE) of the whole server")
      ->capture_default_str()->check(CLI::Range(1, 1024));
  cmd.add_option("--max-room-events", a->max_room_events, "event streams of one room")
      ->capture_default_str()->check(CLI::Range(1, 1024));
  cmd.add_option("--rest-threads", a->rest_threads, "workers for REST beyond the streams")
      ->capture_default_str()->check(CLI::Range(1, 256));
  cmd.add_option("--max-connections-per-address", a->per_address,
                 "connections one client address may hold (0: no cap; behind a proxy, which limits per client)")
      ->capture_default_str()->check(CLI::Range(0, 100000));
  cmd.add_option("--request-deadline", a->request_deadline, "s from a request's first byte to its last")
      ->capture_default_str()->check(CLI::Range(0.1, 60.0));
  return [a] {
    const sigset_t stop_signals = block_stop_signals();  // before the runtime's threads
    web::RuntimeOptions ro;
    ro.levels = a->levels;
    ro.seed = a->seed;
    ro.mode = *game::mode_from_string(a->mode);
    if (a->autoplay_mode == "lookahead" && ro.mode != game::Mode::kAutoplay)
      throw BadInput("--autoplay-mode lookahead: only with --mode autoplay");
    ro.lookahead = a->autoplay_mode == "lookahead";
    ro.hint_threads = a->hint_threads;
    ro.hint_low_priority = a->hint_priority == "idle";
    ro.sessions_dir = a->sessions;
    ro.stream_width = a->width;
    ro.stream_height = a->height;
    // room and viewer ids differ from one start to the next (they name
    // nothing in a game's state; sessions replay without them)
    const auto started = static_cast<uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
    ro.viewer_epoch = static_cast<uint32_t>((started >> 10) & 0xffff);
    std::unique_ptr<web::GameRuntime> runtime;
    try {
      runtime = std::make_unique<web::GameRuntime>(default_arm_model(), default_scene_def(), ro);
    } catch (const std::invalid_argument& e) {
      throw BadInput(e.what());
    }
    web::ServerOptions so;
    so.host = a->host;
    so.port = a->port;
    so.ui_dir = a->ui;
    so.jenga_executable = web::self_executable();  // export jobs run `jenga export` in a child
    so.max_pictures = a->max_pictures;
    so.max_room_pictures = a->max_room_pictures;
    so.max_events = a->max_events;
    so.max_room_events = a->max_room_events;
    so.rest_threads = a->rest_threads;
    so.connections.per_address = a->per_address;
    so.connections.request_deadline_ms = static_cast<int>(a->request_deadline * 1000.0);
    so.rooms.node = a->node;
    so.rooms.max_rooms = a->max_rooms;
    so.rooms.idle = std::chrono::seconds(a->room_idle);
    so.rooms.id_seed = started;
    if (!web::Rooms::valid_node(a->node)) throw BadInput("--node: 1 to 16 of a-z and 0-9, got '" + a->node + "'");
    web::Server server(*runtime, so);
    if (server.bind() < 0) {
      std::cerr << "jenga serve: cannot listen on " << a->host << ":" << a->port << " (in use?)\n";
      return kExitFailure;
    }
    runtime->start();
    {
      SignalStopper stopper(stop_signals, [&server] { server.stop(); });
      std::cout << "jenga: serving on http://" << a->host << ":" << server.port() << "  (Ctrl-C stops)  node "
                << a->node << ", up to " << a->max_rooms << " rooms" << std::endl;
      server.listen();
    }  // the stopper's thread is joined here, before the server goes
    runtime->stop();
    return kExitOk;
  };
}

const bool kServe = register_command({"serve", "the browser game on http://127.0.0.1:8080", 1, setup_serve});

}  // namespace

}  // namespace jenga::app
