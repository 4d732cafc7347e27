// The viewers of one room (issue 18): each browser tab that watches is a
// viewer with its own camera, or none (it sees the room's default view, and
// shares that view's one render with every other such viewer of its size).
// A viewer may follow another (a presenter): it then sees what that one sees.
// Ids are handed out here ("v1-3fa2", "v2-3fa2", ...) so that a client cannot grow the
// table with ids of its own making; a viewer without a stream for a while is
// forgotten.
#pragma once

#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "engine/render/camera.h"

namespace jenga::web {

struct ViewerInfo {
  std::string id;
  std::optional<OrbitView> own;  // its own camera; nullopt: the room's default view
  std::string follows;           // the viewer whose view it shows ("" for none)
  int width = 0, height = 0;     // of its latest stream (0: it has not opened one)
  int streams = 0;               // open picture streams
};

class Viewers {
 public:
  using Clock = std::chrono::steady_clock;
  // `epoch`: the last part of every id (16 bits), new with each room and
  // server start (the caller's choice: no randomness of its own here)
  explicit Viewers(size_t max_viewers = 256, uint32_t epoch = 0);

  // a new viewer's id; nullopt when the room has max_viewers already
  std::optional<std::string> add();
  bool contains(const std::string& id) const;
  std::optional<ViewerInfo> info(const std::string& id) const;
  std::vector<ViewerInfo> list() const;

  // what `id` sees: its own view, the one of the viewer it follows (and so
  // on), or nullopt for the room's default view (also for an unknown id)
  std::optional<OrbitView> view_of(const std::string& id) const;
  // these answer false for an unknown id
  bool set_view(const std::string& id, const OrbitView& view);  // and stops following
  bool reset(const std::string& id);                            // back to the default view
  // nullopt when done, else why not (unknown viewer, itself, a cycle)
  std::optional<std::string> follow(const std::string& id, const std::string& leader);

  // a picture stream of `id` opened at this size / closed
  void opened(const std::string& id, int width, int height);
  void closed(const std::string& id);
  // forgets viewers with no stream that nobody has used for `idle`; how many
  size_t reap(Clock::time_point now, Clock::duration idle);
  size_t size() const;

 private:
  struct Entry {
    ViewerInfo info;
    Clock::time_point used;
  };
  std::optional<OrbitView> view_locked(const std::string& id) const;

  size_t max_;
  mutable std::mutex mutex_;
  std::map<std::string, Entry> viewers_;
  uint64_t next_ = 1;
  // a part of every id new with each room (and server start), so that a tab
  // still holding an id from before a restart is told it is unknown instead
  // of getting someone else's camera
  std::string epoch_;
};

}  // namespace jenga::web
