#include "web/http_transport.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <optional>

namespace jenga::web {

namespace {

using Clock = std::chrono::steady_clock;

// how often a connection waiting for its next request looks at stop()
constexpr int kIdlePollMs = 100;
// a refused connection is drained this long / this much before it is closed
constexpr int kLingerMs = 200;
constexpr size_t kLingerBytes = 1 << 20;

// set by close_after_response() or the logger; read by the connection loop
// of the same thread after each request
thread_local bool t_close_connection = false;

int to_ms(time_t sec, time_t usec) {
  return static_cast<int>(sec * 1000 + usec / 1000);
}

// true when fd is ready for `events` within `ms`, false on timeout or error
bool wait_for(int fd, short events, int ms) {
  pollfd p{fd, events, 0};
  const int n = ::poll(&p, 1, ms);
  return n > 0 && (p.revents & events) && !(p.revents & (POLLERR | POLLNVAL));
}

void ip_and_port(const sockaddr_storage& a, std::string& ip, int& port) {
  char buf[INET6_ADDRSTRLEN] = "";
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    ::inet_ntop(AF_INET, &v4->sin_addr, buf, sizeof buf);
    port = ntohs(v4->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
    ::inet_ntop(AF_INET6, &v6->sin6_addr, buf, sizeof buf);
    port = ntohs(v6->sin6_port);
  }
  ip = buf;
}

// a connected socket as httplib's Stream, reading through a small buffer
// (httplib reads request lines a byte at a time)
class SocketStream final : public httplib::Stream {
 public:
  SocketStream(int fd, int read_ms, int write_ms)
      : fd_(fd), read_ms_(read_ms), write_ms_(write_ms) {}

  // reads of the request under way end by `deadline` (none: each read waits read_ms)
  void set_deadline(Clock::time_point deadline) { deadline_ = deadline; }
  void clear_deadline() { deadline_.reset(); }

  bool is_readable() const override { return pos_ < len_ || wait_for(fd_, POLLIN, read_wait()); }
  bool is_writable() const override { return wait_for(fd_, POLLOUT, write_ms_); }

  ssize_t read(char* ptr, size_t size) override {
    if (pos_ == len_) {
      if (!wait_for(fd_, POLLIN, read_wait())) return -1;
      const ssize_t n = ::recv(fd_, buf_, sizeof buf_, 0);
      if (n <= 0) return n;
      pos_ = 0;
      len_ = static_cast<size_t>(n);
    }
    const size_t n = std::min(size, len_ - pos_);
    std::copy(buf_ + pos_, buf_ + pos_ + n, ptr);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    return ::send(fd_, ptr, size, MSG_NOSIGNAL);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t n = sizeof a;
    if (::getpeername(fd_, reinterpret_cast<sockaddr*>(&a), &n) == 0) ip_and_port(a, ip, port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t n = sizeof a;
    if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n) == 0) ip_and_port(a, ip, port);
  }
  socket_t socket() const override { return fd_; }

  bool buffered() const { return pos_ < len_; }

 private:
  int read_wait() const {
    if (!deadline_) return read_ms_;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(*deadline_ - Clock::now()).count();
    return static_cast<int>(std::clamp<long long>(left, 0, read_ms_));
  }

  int fd_;
  std::optional<Clock::time_point> deadline_;
  int read_ms_, write_ms_;
  char buf_[4096];
  size_t pos_ = 0, len_ = 0;
};

// ends a connection whose request was refused: the answer goes out first,
// then what the client still sends is read and dropped for a moment, so that
// closing with unread bytes does not reset the connection before the client
// has read the answer (a "lingering close")
void linger_close(int fd) {
  ::shutdown(fd, SHUT_WR);
  char sink[4096];
  const auto deadline = Clock::now() + std::chrono::milliseconds(kLingerMs);
  size_t dropped = 0;
  while (dropped < kLingerBytes && Clock::now() < deadline) {
    if (!wait_for(fd, POLLIN, kLingerMs)) break;
    const ssize_t n = ::recv(fd, sink, sizeof sink, 0);
    if (n <= 0) break;
    dropped += static_cast<size_t>(n);
  }
  ::close(fd);
}

// what a connection over its address's cap gets before it is closed
const std::string& too_many_connections() {
  static const std::string answer = [] {
    const std::string body =
        R"({"error":{"code":"too_many_connections","message":"this client address holds as many )"
        R"(connections as the server allows one address; try again"}})";
    return "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nRetry-After: 5\r\n"
           "Connection: close\r\nContent-Length: " +
           std::to_string(body.size()) + "\r\n\r\n" + body;
  }();
  return answer;
}

std::string peer_ip(int fd) {
  sockaddr_storage a{};
  socklen_t n = sizeof a;
  std::string ip;
  int port = 0;
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&a), &n) == 0) ip_and_port(a, ip, port);
  return ip;
}

}  // namespace

WorkerPool::WorkerPool(size_t workers) {
  for (size_t i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
}

WorkerPool::~WorkerPool() { shutdown(); }

void WorkerPool::enqueue(std::function<void()> fn) {
  {
    std::lock_guard lock(mutex_);
    jobs_.push_back(std::move(fn));
    waiting_.store(jobs_.size());
  }
  cv_.notify_one();
}

void WorkerPool::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (shutdown_) return;
    shutdown_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

void WorkerPool::work() {
  while (true) {
    std::function<void()> fn;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return shutdown_ || !jobs_.empty(); });
      if (jobs_.empty()) return;  // shut down, and nothing left
      fn = std::move(jobs_.front());
      jobs_.pop_front();
      waiting_.store(jobs_.size());
      busy_.fetch_add(1);
    }
    fn();
    busy_.fetch_sub(1);
  }
}

httplib::TaskQueue* HardenedHttp::make_pool(size_t workers) {
  auto* pool = new WorkerPool(workers);  // httplib owns it
  pool_.store(pool);
  return pool;
}

bool HardenedHttp::admit(const std::string& ip) {
  std::lock_guard lock(addresses_mutex_);
  int& n = per_address_[ip];
  if (limits_.per_address > 0 && n >= limits_.per_address) {
    if (n == 0) per_address_.erase(ip);
    return false;
  }
  ++n;
  return true;
}

void HardenedHttp::release(const std::string& ip) {
  std::lock_guard lock(addresses_mutex_);
  const auto it = per_address_.find(ip);
  if (it != per_address_.end() && --it->second <= 0) per_address_.erase(it);
}

HardenedHttp::HardenedHttp() {
  // the logger runs after every answer is written, on the connection's thread
  set_logger([](const httplib::Request&, const httplib::Response& res) {
    if (ends_connection(res.status)) t_close_connection = true;
  });
}

bool HardenedHttp::set_backlog(int backlog) {
  const socket_t s = svr_sock_;
  return s != INVALID_SOCKET && backlog > 0 && ::listen(s, backlog) == 0;
}

void HardenedHttp::close_after_response() {
  t_close_connection = true;
}

bool HardenedHttp::ends_connection(int status) {
  return status == 400 || status == 408 || status == 411 || status == 413 || status == 414 ||
         status == 431 || status >= 500;
}

bool HardenedHttp::process_and_close_socket(socket_t sock) {
  const std::string ip = peer_ip(sock);
  if (!admit(ip)) {
    refused_.fetch_add(1);
    const std::string& answer = too_many_connections();
    ::send(sock, answer.data(), answer.size(), MSG_NOSIGNAL);
    linger_close(sock);
    return false;
  }
  // httplib writes an answer's head and body apart: with Nagle on, the body
  // waited for the client's delayed ACK of the head (40 ms on loopback)
  const int one = 1;
  ::setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  connections_.fetch_add(1);
  const bool ok = serve(sock);
  connections_.fetch_sub(1);
  release(ip);
  return ok;
}

bool HardenedHttp::serve(socket_t sock) {
  SocketStream strm(sock, to_ms(read_timeout_sec_, read_timeout_usec_),
                    to_ms(write_timeout_sec_, write_timeout_usec_));
  bool ok = true;
  bool served = false;
  for (size_t left = keep_alive_max_count_; left > 0 && svr_sock_ != INVALID_SOCKET; --left) {
    // wait for the next request, noticing stop() and the keep-alive timeout;
    // a connection idle after a request gives its worker up at once when
    // other connections wait for one
    const auto deadline = Clock::now() + std::chrono::seconds(keep_alive_timeout_sec_);
    bool ready = strm.buffered();
    while (!ready && svr_sock_ != INVALID_SOCKET && Clock::now() < deadline) {
      const WorkerPool* pool = pool_.load();
      if (served && pool && pool->starved()) break;
      pollfd p{sock, POLLIN, 0};
      const int n = ::poll(&p, 1, kIdlePollMs);
      if (n < 0 || (n > 0 && (p.revents & (POLLERR | POLLNVAL)))) break;
      ready = n > 0;
    }
    if (!ready) break;
    t_close_connection = false;
    bool closed = false;
    // the whole request within the deadline from its first byte: a client
    // that trickles its headers loses the connection, not a worker for long
    strm.set_deadline(Clock::now() + std::chrono::milliseconds(limits_.request_deadline_ms));
    ok = process_request(strm, left == 1, closed, nullptr);
    strm.clear_deadline();
    served = true;
    if (t_close_connection) {
      linger_close(sock);
      t_close_connection = false;
      return ok;
    }
    if (!ok || closed) break;
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ok;
}

}  // namespace jenga::web
