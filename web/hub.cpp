#include "web/hub.h"

namespace jenga::web {

void FrameHub::publish(std::shared_ptr<const Frame> frame) {
  {
    std::lock_guard lock(mutex_);
    latest_ = std::move(frame);
  }
  cv_.notify_all();
}

std::shared_ptr<const Frame> FrameHub::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

std::shared_ptr<const Frame> FrameHub::wait_newer(uint64_t after, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return closed_.load() || (latest_ && latest_->seq > after); });
  if (closed_.load() || !latest_ || latest_->seq <= after) return nullptr;
  return latest_;
}

// the state a waiter's predicate reads changes under the mutex: a waiter holds
// it from checking the predicate until it sleeps, so the change lands either
// before the check (seen) or after the sleep began (woken), never between
// (a lost wake-up: sleeping through the notify until the timeout)
void FrameHub::add_viewer() {
  {
    std::lock_guard lock(mutex_);
    viewers_.fetch_add(1);
  }
  cv_.notify_all();
}

void FrameHub::remove_viewer() { viewers_.fetch_sub(1); }

bool FrameHub::wait_for_viewer(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return closed_.load() || viewers_.load() > 0; });
  return !closed_.load() && viewers_.load() > 0;
}

void FrameHub::close() {
  {
    std::lock_guard lock(mutex_);
    closed_.store(true);
  }
  cv_.notify_all();
}

void EventHub::publish(const std::string& type, const std::string& data) {
  {
    std::lock_guard lock(mutex_);
    ring_.push_back({++seq_, type, data});
    while (ring_.size() > capacity_) ring_.pop_front();
  }
  cv_.notify_all();
}

std::vector<Event> EventHub::wait_after(uint64_t after, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return closed_.load() || seq_ > after; });
  std::vector<Event> out;
  for (const Event& e : ring_)
    if (e.seq > after) out.push_back(e);
  return out;
}

uint64_t EventHub::last_seq() const {
  std::lock_guard lock(mutex_);
  return seq_;
}

void EventHub::close() {
  {
    std::lock_guard lock(mutex_);  // as FrameHub::add_viewer: no lost wake-up
    closed_.store(true);
  }
  cv_.notify_all();
}

}  // namespace jenga::web
