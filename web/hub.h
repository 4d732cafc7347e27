// Publish/subscribe for the threads of the server (DESIGN.md "Threads"):
//  - FrameHub: the render thread publishes {seq, jpeg}; every viewer waits for
//    a frame newer than the one it sent and skips stale ones. One render and
//    one encode per frame, however many viewers.
//  - EventHub: state changes and turn results as server-sent events, a ring of
//    the latest ones; a slow subscriber misses old events, never blocks.
// Waits take a timeout so that streaming threads notice shutdown promptly.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace jenga::web {

struct Frame {
  uint64_t seq = 0;
  int width = 0, height = 0;
  std::vector<uint8_t> jpeg;
};

class FrameHub {
 public:
  void publish(std::shared_ptr<const Frame> frame);
  std::shared_ptr<const Frame> latest() const;
  // the newest frame with seq > after, or nullptr after `timeout` or close()
  std::shared_ptr<const Frame> wait_newer(uint64_t after, std::chrono::milliseconds timeout) const;

  // viewers: the render thread renders only while someone watches
  void add_viewer();
  void remove_viewer();
  int viewers() const { return viewers_.load(); }
  // blocks until someone watches (or close / timeout); true if someone does
  bool wait_for_viewer(std::chrono::milliseconds timeout) const;

  void close();
  bool closed() const { return closed_.load(); }

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::shared_ptr<const Frame> latest_;
  // changed under mutex_ (so no waiter misses the change), read anywhere
  std::atomic<int> viewers_{0};
  std::atomic<bool> closed_{false};
};

struct Event {
  uint64_t seq = 0;
  std::string type;  // "state", "turn", "error", ...
  std::string data;  // JSON text
};

class EventHub {
 public:
  explicit EventHub(size_t capacity = 256) : capacity_(capacity) {}
  void publish(const std::string& type, const std::string& data);
  // events with seq > after, waiting up to `timeout` for at least one
  std::vector<Event> wait_after(uint64_t after, std::chrono::milliseconds timeout) const;
  uint64_t last_seq() const;
  void close();
  bool closed() const { return closed_.load(); }

 private:
  size_t capacity_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::deque<Event> ring_;
  uint64_t seq_ = 0;
  std::atomic<bool> closed_{false};  // changed under mutex_, read anywhere
};

}  // namespace jenga::web
