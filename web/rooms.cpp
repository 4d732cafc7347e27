#include "web/rooms.h"

#include <malloc.h>

#include <cstdio>
#include <regex>

namespace jenga::web {

namespace {

using nlohmann::json;

const std::regex kRoomId("[a-z0-9][a-z0-9-]{0,39}");
const std::regex kNode("[a-z0-9]{1,16}");

}  // namespace

bool Rooms::valid_id(const std::string& id) { return std::regex_match(id, kRoomId); }

bool Rooms::valid_node(const std::string& node) { return std::regex_match(node, kNode); }

Rooms::Rooms(GameRuntime& main, const RoomsOptions& options)
    : options_(options),
      // the default room belongs to the caller: this pointer never deletes it
      main_(std::shared_ptr<GameRuntime>(&main, [](GameRuntime*) {})),
      ids_(options.id_seed) {
  if (!valid_node(options_.node))
    throw std::invalid_argument("node '" + options_.node + "': 1 to 16 of a-z and 0-9");
  if (options_.max_rooms < 1) throw std::invalid_argument("max_rooms: at least 1 (the default room)");
  rooms_[kDefaultRoom] = {"", main_, std::chrono::system_clock::now()};
  sweeper_ = std::thread([this] { sweeper(); });
}

Rooms::~Rooms() {
  {
    std::lock_guard lock(sweep_mutex_);
    stopping_ = true;
  }
  sweep_cv_.notify_all();
  sweeper_.join();
  std::map<std::string, Entry> rooms;
  {
    std::lock_guard lock(mutex_);
    rooms.swap(rooms_);
  }
  for (auto& [id, e] : rooms)
    if (e.room != main_) e.room->stop();
}

std::shared_ptr<GameRuntime> Rooms::find(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = rooms_.find(id);
  return it == rooms_.end() ? nullptr : it->second.room;
}

std::variant<std::string, RoomRefusal> Rooms::create(const RoomRequest& request) {
  std::string id;
  uint32_t epoch = 0;
  {
    std::lock_guard lock(mutex_);
    if (static_cast<int>(rooms_.size()) >= options_.max_rooms)
      return RoomRefusal{503, "too_many_rooms",
                         "this server holds " + std::to_string(options_.max_rooms) +
                             " rooms, its most; try again when one has closed"};
    do {
      char hex[8];
      std::snprintf(hex, sizeof hex, "%06llx", static_cast<unsigned long long>(ids_() & 0xffffff));
      id = options_.node + "-" + hex;
    } while (rooms_.count(id));
    epoch = static_cast<uint32_t>(ids_() & 0xffff);
    // held while the room is made (outside the lock), so that the cap holds
    rooms_[id] = {request.name, nullptr, std::chrono::system_clock::now()};
  }
  const GameRuntime& m = *main_;
  RuntimeOptions o = m.options();
  o.levels = request.levels.value_or(o.levels);
  o.seed = request.seed.value_or(o.seed);
  o.mode = request.mode.value_or(o.mode);
  o.lookahead = o.mode == game::Mode::kAutoplay && request.lookahead.value_or(request.mode ? false : o.lookahead);
  o.session_tag = id;
  o.viewer_epoch = epoch;
  std::shared_ptr<GameRuntime> room;
  try {
    room = std::make_shared<GameRuntime>(m.model(), m.scene(), o);
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    rooms_.erase(id);
    return RoomRefusal{422, "bad_game", std::string("the room's game cannot be made: ") + e.what()};
  }
  room->start();
  std::lock_guard lock(mutex_);
  rooms_[id].room = room;
  return id;
}

bool Rooms::close(const std::string& id) {
  std::shared_ptr<GameRuntime> room;
  {
    std::lock_guard lock(mutex_);
    const auto it = rooms_.find(id);
    if (it == rooms_.end() || !it->second.room || it->second.room == main_) return false;
    room = it->second.room;
    rooms_.erase(it);
  }
  // its streams see the hubs closed and end; the last of them frees the room
  room->stop();
  room.reset();
  // a room's world and renderer are freed on the threads that made them,
  // into glibc's per-thread arenas, which keep the pages: give them back so
  // that the server's size says what it holds
  malloc_trim(0);
  return true;
}

std::vector<std::string> Rooms::sweep() {
  std::vector<std::string> idle;
  std::vector<std::shared_ptr<GameRuntime>> all;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, e] : rooms_) {
      if (!e.room) continue;
      all.push_back(e.room);
      if (e.room == main_) continue;
      const Presence& p = e.room->presence();
      if (p.pictures.load() == 0 && p.events.load() == 0 &&
          p.idle_seconds() > static_cast<double>(options_.idle.count()))
        idle.push_back(id);
    }
  }
  for (const auto& room : all) {
    room->viewers().reap(Viewers::Clock::now(), options_.viewer_idle);
    room->forget_playbacks();
  }
  std::vector<std::string> closed;
  for (const std::string& id : idle)
    if (close(id)) closed.push_back(id);
  return closed;
}

void Rooms::sweeper() {
  std::unique_lock lock(sweep_mutex_);
  while (!stopping_) {
    sweep_cv_.wait_for(lock, options_.sweep, [this] { return stopping_; });
    if (stopping_) break;
    lock.unlock();
    sweep();
    lock.lock();
  }
}

json Rooms::describe_locked(const std::string& id, const Entry& e) const {
  json out = {{"id", id},
              {"name", e.name.empty() ? (id == kDefaultRoom ? std::string("Main room") : id) : e.name},
              {"url", "/rooms/" + id + "/"},
              {"node", options_.node}};
  if (!e.room) {
    out["starting"] = true;
    return out;
  }
  const auto p = e.room->published();
  const game::GameSnapshot& g = p->game;
  const Presence& presence = e.room->presence();
  out["mode"] = game::to_string(g.mode);
  if (g.mode == game::Mode::kAutoplay) out["autoplay"] = p->lookahead ? "lookahead" : "honest";
  out["levels"] = g.levels;
  out["seed"] = g.seed;
  out["turn"] = g.turns() + (g.turn ? 1 : 0);
  out["over"] = g.over;
  out["viewers"] = e.room->viewers().size();
  out["pictures"] = presence.pictures.load();
  out["events"] = presence.events.load();
  out["idle_s"] = presence.idle_seconds();
  out["session"] = p->session_id;
  return out;
}

void Rooms::end_streams() {
  std::lock_guard lock(mutex_);
  for (auto& [id, e] : rooms_)
    if (e.room) {
      e.room->frames().close();
      e.room->events().close();
    }
}

json Rooms::list() const {
  std::lock_guard lock(mutex_);
  json rooms = json::array();
  // the default room first, then the others by id
  if (const auto it = rooms_.find(kDefaultRoom); it != rooms_.end()) rooms.push_back(describe_locked(it->first, it->second));
  for (const auto& [id, e] : rooms_)
    if (id != kDefaultRoom) rooms.push_back(describe_locked(id, e));
  return {{"node", options_.node}, {"max_rooms", options_.max_rooms}, {"rooms", rooms}};
}

std::optional<json> Rooms::describe(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = rooms_.find(id);
  if (it == rooms_.end()) return std::nullopt;
  return describe_locked(it->first, it->second);
}

size_t Rooms::size() const {
  std::lock_guard lock(mutex_);
  return rooms_.size();
}

std::set<std::string> Rooms::live_sessions() const {
  std::lock_guard lock(mutex_);
  std::set<std::string> out;
  for (const auto& [id, e] : rooms_)
    if (e.room) out.insert(e.room->published()->session_id);
  return out;
}

}  // namespace jenga::web
