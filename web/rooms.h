// Rooms (issue 18): one server holds many games. A room is one GameRuntime
// (its own sim and render threads, world, session recording, plan jobs,
// events and viewers) with an id in the URL, /rooms/{id}/...; the routes
// without /rooms/ are the default room "main", which the server was given
// and which never closes. Rooms made by clients get "<node>-<6 hex>" ids, the
// node naming the server process, so that a proxy in front of several
// servers sends a room's traffic to the one that holds it (deploy/nginx/).
// A room nobody watches or uses for RoomsOptions::idle is closed; its
// session file stays.
#pragma once

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <variant>

#include "web/runtime.h"

namespace jenga::web {

inline constexpr const char* kDefaultRoom = "main";

struct RoomsOptions {
  std::string node = "local";  // [a-z0-9]{1,16}: the first part of every new room's id
  int max_rooms = 8;           // the default room included
  std::chrono::seconds idle{600};
  // how often idle rooms and viewers are looked for
  std::chrono::milliseconds sweep{5000};
  // a viewer (tab) without a stream is forgotten after this
  std::chrono::seconds viewer_idle{120};
  // draws the hex of new room ids and each room's viewer-id epoch (web/viewers.h).
  // Not a game's randomness: ids only need to differ between server starts,
  // so jenga serve passes its start time; tests pass what they like
  uint64_t id_seed = 1;
};

struct RoomRequest {
  std::string name;
  std::optional<int> levels;
  std::optional<uint64_t> seed;
  std::optional<game::Mode> mode;
  std::optional<bool> lookahead;  // autoplay: the look-ahead opponent
};

struct RoomRefusal {
  int status = 503;
  std::string code, message;
};

class Rooms {
 public:
  // `main` is the default room (not owned: its owner starts and stops it);
  // new rooms copy its model, scene and options, and start at once
  Rooms(GameRuntime& main, const RoomsOptions& options);
  ~Rooms();  // closes every room it made
  Rooms(const Rooms&) = delete;
  Rooms& operator=(const Rooms&) = delete;

  static bool valid_id(const std::string& id);
  static bool valid_node(const std::string& node);

  // the room with this id ("main" is the default one); nullptr if none
  std::shared_ptr<GameRuntime> find(const std::string& id) const;
  std::shared_ptr<GameRuntime> main() const { return main_; }

  // a new room, started; or why not (too many rooms, a game that cannot be made)
  std::variant<std::string, RoomRefusal> create(const RoomRequest& request);
  // stops the room and forgets it; false for an unknown id. The default room
  // cannot be closed (the caller refuses it)
  bool close(const std::string& id);
  // closes rooms idle for options.idle and forgets idle viewers; the rooms closed
  std::vector<std::string> sweep();

  // ends every room's streams (the server stops): their hubs close
  void end_streams();
  nlohmann::json list() const;
  std::optional<nlohmann::json> describe(const std::string& id) const;
  size_t size() const;
  // the session files the rooms are recording now
  std::set<std::string> live_sessions() const;
  bool is_live(const std::string& session) const { return live_sessions().count(session) > 0; }
  const RoomsOptions& options() const { return options_; }

 private:
  struct Entry {
    std::string name;
    std::shared_ptr<GameRuntime> room;
    std::chrono::system_clock::time_point created;
  };
  nlohmann::json describe_locked(const std::string& id, const Entry& e) const;
  void sweeper();

  RoomsOptions options_;
  std::shared_ptr<GameRuntime> main_;
  mutable std::mutex mutex_;
  std::map<std::string, Entry> rooms_;  // main included
  std::mt19937_64 ids_;                  // the hex of new ids (not a game's randomness)
  std::mutex sweep_mutex_;
  std::condition_variable sweep_cv_;
  bool stopping_ = false;
  std::thread sweeper_;
};

}  // namespace jenga::web
