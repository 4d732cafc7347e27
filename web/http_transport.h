// httplib 0.11.4's Server with its connection loop replaced, for two things
// the library cannot be told at run time:
//  - the listen backlog: 0.11.4 listens with a fixed backlog of 5, so a burst
//    of viewers connecting at once is refused by the kernel; set_backlog()
//    listens again on the bound socket with a larger one (Linux allows it);
//  - smuggling: 0.11.4 reads no body on GET and keeps the connection open
//    after refusing a request, so the bytes of a refused request's body are
//    read as the next request. Here a connection ends after an answer that
//    refuses the request itself (400, 408, 411, 413, 414, 431, 5xx) or when
//    a handler asks for it, so what follows a refused request is never run;
//  - slow and hostile clients (issue 18): a request (line, headers, body)
//    must arrive within a deadline from its first byte; one client address
//    holds at most so many connections (more are answered 503 and closed at
//    once); and while connections wait for a worker, connections idle
//    between keep-alive requests give theirs up first.
#pragma once

#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace jenga::web {

// httplib's ThreadPool, and how many connections wait for a worker
class WorkerPool final : public httplib::TaskQueue {
 public:
  explicit WorkerPool(size_t workers);
  ~WorkerPool() override;
  void enqueue(std::function<void()> fn) override;
  void shutdown() override;
  size_t waiting() const { return waiting_.load(); }
  // connections wait and every worker is busy (a job just queued while a
  // worker is free is not: that worker takes it in a moment)
  bool starved() const { return waiting_.load() > 0 && busy_.load() >= threads_.size(); }
  size_t workers() const { return threads_.size(); }

 private:
  void work();
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  std::atomic<size_t> waiting_{0}, busy_{0};
  bool shutdown_ = false;
  std::vector<std::thread> threads_;
};

struct ConnectionLimits {
  int per_address = 128;        // connections one client address holds at once; 0: no cap
  int request_deadline_ms = 3000;  // from a request's first byte to its last
};

class HardenedHttp : public httplib::Server {
 public:
  HardenedHttp();

  // the task queue for httplib (new_task_queue), watched for waiting connections
  httplib::TaskQueue* make_pool(size_t workers);
  void set_limits(const ConnectionLimits& limits) { limits_ = limits; }
  // open connections now (all addresses), and refusals of the per-address cap so far
  int connections() const { return connections_.load(); }
  uint64_t refused_connections() const { return refused_.load(); }

  // listens again on the bound socket with `backlog`; call after bind. False
  // when not bound or the kernel refused.
  bool set_backlog(int backlog);

  // the connection of the request this thread handles now ends after its
  // answer (from a handler or the pre-routing handler)
  static void close_after_response();

  // whether the status refuses the request as a whole (see above)
  static bool ends_connection(int status);

 private:
  bool process_and_close_socket(socket_t sock) override;
  bool serve(socket_t sock);
  // counts a connection of `ip`; false when that address is at its cap
  bool admit(const std::string& ip);
  void release(const std::string& ip);

  ConnectionLimits limits_;
  std::atomic<WorkerPool*> pool_{nullptr};
  std::mutex addresses_mutex_;
  std::map<std::string, int> per_address_;
  std::atomic<int> connections_{0};
  std::atomic<uint64_t> refused_{0};
};

}  // namespace jenga::web
