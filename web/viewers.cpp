#include "web/viewers.h"

#include <cstdio>

namespace jenga::web {

namespace {

// a chain of followers longer than this is refused (and never walked further)
constexpr int kMaxFollowDepth = 8;

}  // namespace

Viewers::Viewers(size_t max_viewers, uint32_t epoch) : max_(max_viewers) {
  char hex[8];
  std::snprintf(hex, sizeof hex, "%04x", static_cast<unsigned>(epoch & 0xffff));
  epoch_ = hex;
}

std::optional<std::string> Viewers::add() {
  std::lock_guard lock(mutex_);
  if (viewers_.size() >= max_) return std::nullopt;
  std::string id = std::to_string(next_++);
  id.insert(id.begin(), 'v');  // (not "v" + ...: g++ 12 warns of a false -Wrestrict there)
  id += '-';
  id += epoch_;
  viewers_[id] = {ViewerInfo{id, std::nullopt, "", 0, 0, 0}, Clock::now()};
  return id;
}

bool Viewers::contains(const std::string& id) const {
  std::lock_guard lock(mutex_);
  return viewers_.count(id) > 0;
}

std::optional<ViewerInfo> Viewers::info(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = viewers_.find(id);
  if (it == viewers_.end()) return std::nullopt;
  return it->second.info;
}

std::vector<ViewerInfo> Viewers::list() const {
  std::lock_guard lock(mutex_);
  std::vector<ViewerInfo> out;
  for (const auto& [id, e] : viewers_) out.push_back(e.info);
  return out;
}

std::optional<OrbitView> Viewers::view_locked(const std::string& id) const {
  std::string at = id;
  for (int depth = 0; depth < kMaxFollowDepth; ++depth) {
    const auto it = viewers_.find(at);
    if (it == viewers_.end()) return std::nullopt;
    if (it->second.info.follows.empty()) return it->second.info.own;
    at = it->second.info.follows;
  }
  return std::nullopt;
}

std::optional<OrbitView> Viewers::view_of(const std::string& id) const {
  std::lock_guard lock(mutex_);
  return view_locked(id);
}

bool Viewers::set_view(const std::string& id, const OrbitView& view) {
  std::lock_guard lock(mutex_);
  const auto it = viewers_.find(id);
  if (it == viewers_.end()) return false;
  it->second.info.own = view;
  it->second.info.follows.clear();
  it->second.used = Clock::now();
  return true;
}

bool Viewers::reset(const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto it = viewers_.find(id);
  if (it == viewers_.end()) return false;
  it->second.info.own.reset();
  it->second.info.follows.clear();
  it->second.used = Clock::now();
  return true;
}

std::optional<std::string> Viewers::follow(const std::string& id, const std::string& leader) {
  std::lock_guard lock(mutex_);
  const auto it = viewers_.find(id);
  if (it == viewers_.end()) return "no viewer '" + id + "'";
  if (!viewers_.count(leader)) return "no viewer '" + leader + "' to follow";
  if (leader == id) return "a viewer cannot follow itself";
  // the leader's chain must not lead back here, nor be too long to walk
  std::string at = leader;
  for (int depth = 0;; ++depth) {
    if (depth >= kMaxFollowDepth - 1) return "'" + leader + "' is at the end of too long a chain of followers";
    const auto l = viewers_.find(at);
    if (l == viewers_.end() || l->second.info.follows.empty()) break;
    at = l->second.info.follows;
    if (at == id) return "'" + leader + "' follows '" + id + "' already (a cycle)";
  }
  it->second.info.follows = leader;
  it->second.info.own.reset();
  it->second.used = Clock::now();
  return std::nullopt;
}

void Viewers::opened(const std::string& id, int width, int height) {
  std::lock_guard lock(mutex_);
  const auto it = viewers_.find(id);
  if (it == viewers_.end()) return;
  it->second.info.width = width;
  it->second.info.height = height;
  ++it->second.info.streams;
  it->second.used = Clock::now();
}

void Viewers::closed(const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto it = viewers_.find(id);
  if (it == viewers_.end()) return;
  --it->second.info.streams;
  it->second.used = Clock::now();
}

size_t Viewers::reap(Clock::time_point now, Clock::duration idle) {
  std::lock_guard lock(mutex_);
  size_t n = 0;
  for (auto it = viewers_.begin(); it != viewers_.end();) {
    if (it->second.info.streams <= 0 && now - it->second.used > idle) {
      it = viewers_.erase(it);
      ++n;
    } else {
      ++it;
    }
  }
  // who followed a forgotten viewer sees the default view again
  for (auto& [id, e] : viewers_)
    if (!e.info.follows.empty() && !viewers_.count(e.info.follows)) e.info.follows.clear();
  return n;
}

size_t Viewers::size() const {
  std::lock_guard lock(mutex_);
  return viewers_.size();
}

}  // namespace jenga::web
