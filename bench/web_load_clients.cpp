#include "bench/web_load_clients.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <malloc.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

namespace jenga::bench {

namespace {

using nlohmann::json;

constexpr int kPollMs = 100;                          // reader threads notice close() this fast
constexpr size_t kCompactAt = 1 << 20;                // parsed stream bytes dropped past this
constexpr const char* kBoundary = "\r\n--frame\r\n";  // after every JPEG (web/server.cpp)
constexpr size_t kBoundaryLength = 11;

bool send_all(int fd, const std::string& s) {
  size_t sent = 0;
  while (sent < s.size()) {
    const ssize_t n = ::send(fd, s.data() + sent, s.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

// the size a baseline or progressive JPEG says it is (its SOF segment); 0, 0 if none
std::pair<int, int> jpeg_size(const unsigned char* p, size_t n) {
  size_t i = 2;
  while (i + 9 < n) {
    if (p[i] != 0xFF) return {0, 0};
    const unsigned char marker = p[i + 1];
    const size_t length = (static_cast<size_t>(p[i + 2]) << 8) | p[i + 3];
    if (marker >= 0xC0 && marker <= 0xC3)
      return {(p[i + 7] << 8) | p[i + 8], (p[i + 5] << 8) | p[i + 6]};
    i += 2 + length;
  }
  return {0, 0};
}

}  // namespace

ProcessStats process_stats() {
  ProcessStats s;
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Threads:", 0) == 0) s.threads = std::stoi(line.substr(8));
    if (line.rfind("VmRSS:", 0) == 0) s.rss_kb = std::stol(line.substr(6));
  }
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator("/proc/self/fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec))
    ++s.fds;
  const struct mallinfo2 m = mallinfo2();
  s.heap_kb = static_cast<long>((m.uordblks + m.hblkhd) / 1024);
  return s;
}

CpuTimes cpu_times() {
  CpuTimes c;
  const double tick = static_cast<double>(::sysconf(_SC_CLK_TCK));
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator("/proc/self/task", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    std::ifstream in(it->path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t open = stat.find('('), close = stat.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;  // the thread has ended
    const std::string comm = stat.substr(open + 1, close - open - 1);
    std::istringstream rest(stat.substr(close + 2));
    std::vector<std::string> f((std::istream_iterator<std::string>(rest)),
                               std::istream_iterator<std::string>());
    if (f.size() < 17) continue;
    // fields after the name: state is 0, utime 11, stime 12, nice 16
    const double t = (std::stod(f[11]) + std::stod(f[12])) / tick;
    if (comm.rfind("llvmpipe", 0) == 0)
      c.rasterizer += t;
    else if (std::stoi(f[16]) > 0)
      c.niced += t;
    else
      c.other += t;
  }
  std::ifstream in("/proc/stat");
  std::string cpu;
  in >> cpu;  // "cpu": all cores
  double v[8] = {};
  for (double& x : v) in >> x;
  // user nice system idle iowait irq softirq steal
  c.machine_total = (v[0] + v[1] + v[2] + v[3] + v[4] + v[5] + v[6] + v[7]) / tick;
  c.machine_busy = c.machine_total - (v[3] + v[4]) / tick;
  return c;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(k, 1, v.size()) - 1];
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

int connect_to(int port, const std::string& from) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  if (!from.empty()) {
    sockaddr_in b{};
    b.sin_family = AF_INET;
    b.sin_port = 0;
    if (::inet_pton(AF_INET, from.c_str(), &b.sin_addr) != 1 ||
        ::bind(fd, reinterpret_cast<sockaddr*>(&b), sizeof b) != 0) {
      ::close(fd);
      return -1;
    }
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::string room_base(const std::string& room) {
  return room.empty() ? "/" : "/rooms/" + room + "/";
}

bool Dechunker::feed(const char* data, size_t n, std::string& out) {
  size_t i = 0;
  while (i < n && state_ != State::kDone) {
    switch (state_) {
      case State::kSize: {
        // "<hex>[;ext]\r\n"
        const char c = data[i++];
        if (c != '\n') {
          line_.push_back(c);
          if (line_.size() > 64) return false;
          break;
        }
        if (line_.empty() || line_.back() != '\r') return false;
        char* end = nullptr;
        left_ = std::strtoul(line_.c_str(), &end, 16);
        if (end == line_.c_str()) return false;
        line_.clear();
        state_ = left_ == 0 ? State::kDone : State::kData;
        break;
      }
      case State::kData: {
        const size_t take = std::min(left_, n - i);
        out.append(data + i, take);
        i += take;
        left_ -= take;
        if (left_ == 0) state_ = State::kDataEnd;
        break;
      }
      case State::kDataEnd: {
        // the CRLF after a chunk's data
        line_.push_back(data[i++]);
        if (line_.size() == 2) {
          if (line_ != "\r\n") return false;
          line_.clear();
          state_ = State::kSize;
        }
        break;
      }
      case State::kDone:
        break;
    }
  }
  return true;
}

ResponseStream::~ResponseStream() {
  close();
}

void ResponseStream::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool ResponseStream::pump(std::string& body) {
  if (fd_ < 0) return false;
  char buf[65536];
  const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
  if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
  if (n == 0) return false;
  const char* data = buf;
  size_t len = static_cast<size_t>(n);
  std::string rest;
  if (!has_head()) {
    raw_.append(buf, len);
    const size_t end = raw_.find("\r\n\r\n");
    if (end == std::string::npos) return raw_.size() < 65536;
    head_ = raw_.substr(0, end + 4);
    if (head_.rfind("HTTP/1.1 ", 0) != 0) return false;
    status_ = std::atoi(head_.c_str() + 9);
    chunked_ = head_.find("Transfer-Encoding: chunked") != std::string::npos;
    rest = raw_.substr(end + 4);
    raw_.clear();
    data = rest.data();
    len = rest.size();
  }
  if (!chunked_) {
    // an answer with Content-Length (a refusal): kept with the head
    head_.append(data, len);
    return true;
  }
  return chunks_.feed(data, len, body) && !chunks_.done();
}

Tab::Tab(int port, TabOptions options) : port_(port), options_(std::move(options)) {}

Tab::~Tab() {
  close();
}

bool Tab::open() {
  const std::string base = room_base(options_.room);
  std::string query;
  if (options_.viewer) {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(10, 0);
    c.set_tcp_nodelay(true);  // as browsers do: the body does not wait for the head's ACK
    auto r = c.Post((base + "api/viewers").c_str(), "{}", "application/json");
    if (!r || r->status != 201) return false;
    viewer_ = json::parse(r->body).value("viewer", "");
    if (viewer_.empty()) return false;
    query = "viewer=" + viewer_;
  }
  if (options_.width > 0 && options_.height > 0) {
    if (!query.empty()) query += '&';
    query +=
        "width=" + std::to_string(options_.width) + "&height=" + std::to_string(options_.height);
  }
  const auto request = [](const std::string& target) {
    return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: */*\r\n\r\n";
  };
  const int pfd = connect_to(port_);
  if (pfd < 0) return false;
  picture_ = std::make_unique<ResponseStream>(pfd);
  if (!send_all(pfd, request(base + "stream.mjpg" + (query.empty() ? "" : "?" + query))))
    return false;
  if (options_.events) {
    const int efd = connect_to(port_);
    if (efd < 0) return false;
    events_stream_ = std::make_unique<ResponseStream>(efd);
    if (!send_all(efd, request(base + "api/events"))) return false;
  }
  thread_ = std::thread([this] { run(); });
  return true;
}

void Tab::close() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  picture_.reset();
  events_stream_.reset();
}

void Tab::run() {
  bool picture_open = true, events_open = events_stream_ != nullptr;
  while (!stop_ && (picture_open || events_open)) {
    pollfd p[2];
    int n = 0;
    int pi = -1, ei = -1;
    if (picture_open) {
      pi = n;
      p[n++] = {picture_->fd(), POLLIN, 0};
    }
    if (events_open) {
      ei = n;
      p[n++] = {events_stream_->fd(), POLLIN, 0};
    }
    if (::poll(p, static_cast<nfds_t>(n), kPollMs) <= 0) continue;
    if (pi >= 0 && p[pi].revents) {
      picture_open = picture_->pump(picture_body_);
      if (picture_->has_head()) picture_status_ = picture_->status();
      parse_parts();
    }
    if (ei >= 0 && p[ei].revents) {
      events_open = events_stream_->pump(events_body_);
      if (events_stream_->has_head()) events_status_ = events_stream_->status();
      // events end with a blank line; comments (": ping") are not events
      size_t at = 0;
      for (size_t end; (end = events_body_.find("\n\n", at)) != std::string::npos; at = end + 2)
        if (events_body_[at] != ':') ++events_;
      events_body_.erase(0, at);
    }
  }
  ended_ = !picture_open && !events_open;
}

void Tab::parse_parts() {
  std::string& b = picture_body_;
  if (!preamble_) {
    if (b.size() < 9) return;
    if (b.compare(0, 9, "--frame\r\n") != 0) {
      ++bad_frames_;
      b.clear();
      return;
    }
    preamble_ = true;
    parsed_ = 9;
  }
  while (true) {
    const size_t head_end = b.find("\r\n\r\n", parsed_);
    if (head_end == std::string::npos) break;
    const size_t cl = b.find("Content-Length: ", parsed_);
    if (cl == std::string::npos || cl > head_end) {
      ++bad_frames_;
      parsed_ = head_end + 4;
      continue;
    }
    const size_t length = std::strtoul(b.c_str() + cl + 16, nullptr, 10);
    const size_t start = head_end + 4, end = start + length;
    if (b.size() < end + kBoundaryLength) break;
    const auto* jpeg = reinterpret_cast<const unsigned char*>(b.data() + start);
    const bool whole = length > 4 && jpeg[0] == 0xFF && jpeg[1] == 0xD8 &&
                       jpeg[length - 2] == 0xFF && jpeg[length - 1] == 0xD9 &&
                       b.compare(end, kBoundaryLength, kBoundary) == 0;
    if (!whole) {
      ++bad_frames_;
    } else {
      const auto now = Clock::now();
      if (frames_.load() == 0) {
        const auto [w, h] = jpeg_size(jpeg, length);
        frame_w_ = w;
        frame_h_ = h;
      } else {
        const double gap = std::chrono::duration<double>(now - last_frame_).count();
        if (gap > max_gap_.load()) max_gap_ = gap;
      }
      last_frame_ = now;
      ++frames_;
    }
    parsed_ = end + kBoundaryLength;
  }
  if (parsed_ >= kCompactAt || parsed_ == b.size()) {
    b.erase(0, parsed_);
    parsed_ = 0;
  }
}

RestLoad::RestLoad(int port, std::vector<std::string> paths, double rate, double phase)
    : port_(port), paths_(std::move(paths)), rate_(rate), phase_(phase) {}

RestLoad::~RestLoad() {
  stop();
}

void RestLoad::start() {
  thread_ = std::thread([this] {
    httplib::Client c("127.0.0.1", port_);
    c.set_keep_alive(true);
    c.set_tcp_nodelay(true);
    c.set_read_timeout(10, 0);
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1 / rate_));
    auto next = Clock::now() + std::chrono::duration_cast<Clock::duration>(period * phase_);
    for (size_t i = 0; !stop_; ++i) {
      std::this_thread::sleep_until(next);
      next += period;
      // a slow answer delays this client only; it does not make up the lost requests in a burst
      if (next < Clock::now()) next = Clock::now();
      const std::string& path = paths_[i % paths_.size()];
      const auto t0 = Clock::now();
      auto r = c.Get(path.c_str());
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      std::lock_guard lock(mutex_);
      answers_.push_back({t0, r && r->status == 200 ? ms : -1});
    }
  });
}

void RestLoad::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

std::vector<double> RestLoad::latencies(Clock::time_point from, Clock::time_point to) const {
  std::lock_guard lock(mutex_);
  std::vector<double> out;
  for (const auto& [t, ms] : answers_)
    if (t >= from && t <= to && ms >= 0) out.push_back(ms);
  return out;
}

int RestLoad::errors(Clock::time_point from, Clock::time_point to) const {
  std::lock_guard lock(mutex_);
  int n = 0;
  for (const auto& [t, ms] : answers_) n += t >= from && t <= to && ms < 0 ? 1 : 0;
  return n;
}

CameraDrags::CameraDrags(int port, std::vector<DraggedCamera> cameras, double every_s,
                         double drag_s)
    : port_(port), cameras_(std::move(cameras)), every_(every_s), drag_(drag_s) {}

CameraDrags::~CameraDrags() {
  stop();
}

namespace {
bool post_camera(httplib::Client& c, const DraggedCamera& cam, double azimuth) {
  const json body = {{"viewer", cam.viewer}, {"azimuth", azimuth}};
  auto r = c.Post((room_base(cam.room) + "api/camera").c_str(), body.dump(), "application/json");
  return r && r->status == 200;
}
}  // namespace

bool CameraDrags::start() {
  httplib::Client c("127.0.0.1", port_);
  c.set_tcp_nodelay(true);
  bool ok = true;
  for (const DraggedCamera& cam : cameras_) ok = post_camera(c, cam, cam.azimuth0) && ok;
  thread_ = std::thread([this] { run(); });
  return ok;
}

void CameraDrags::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

std::vector<double> CameraDrags::latencies() const {
  std::lock_guard lock(mutex_);
  return latencies_;
}

void CameraDrags::run() {
  constexpr double kSwing = 0.5;                         // rad a drag turns the camera
  constexpr auto kMove = std::chrono::milliseconds(33);  // a move a frame, as a browser sends them
  std::map<std::string, std::unique_ptr<httplib::Client>> clients;
  for (const DraggedCamera& cam : cameras_)
    if (!clients.count(cam.room)) {
      clients[cam.room] = std::make_unique<httplib::Client>("127.0.0.1", port_);
      clients[cam.room]->set_keep_alive(true);
      // as browsers do: without it each POST's body waits for the ACK of its head (Nagle), 40 ms
      clients[cam.room]->set_tcp_nodelay(true);
    }
  const auto t0 = Clock::now();
  const double n = static_cast<double>(cameras_.size());
  auto next = t0;
  while (!stop_) {
    next += kMove;
    std::this_thread::sleep_until(next);
    if (next < Clock::now()) next = Clock::now();
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    for (size_t i = 0; i < cameras_.size(); ++i) {
      // camera i drags from offset + k * every for `drag` s, out and back on alternate drags
      const double local = t - every_ * (0.5 + static_cast<double>(i)) / n;
      if (local < 0) continue;
      const double k = std::floor(local / every_);
      const double into = local - k * every_;
      if (into > drag_) continue;
      const double s = into / drag_;
      const double azimuth =
          cameras_[i].azimuth0 + kSwing * (static_cast<long>(k) % 2 == 0 ? s : 1 - s);
      const auto m0 = Clock::now();
      const bool ok = post_camera(*clients[cameras_[i].room], cameras_[i], azimuth);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - m0).count();
      ++moves_;
      if (!ok) {
        ++errors_;
        continue;
      }
      std::lock_guard lock(mutex_);
      latencies_.push_back(ms);
    }
  }
}

}  // namespace jenga::bench
