// A real runtime (physics, renderer) on a small tower behind a Server bound
// to any free port, for the web tests; and a raw-socket HTTP exchange for
// requests httplib's client would not send.
#pragma once

// the project's headers (Eigen) before httplib's: httplib's system headers
// leave macros that break Eigen's
#include "robots/model_io.h"
#include "web/server.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

namespace jenga::web::testing {

// how much slower everything runs under a sanitizer (scripts/sanitize.sh):
// the limits on how long the server takes to do something scale with it
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr int kSlowdown = 20;
#else
inline constexpr int kSlowdown = 1;
#endif

struct TestServer {
  std::filesystem::path dir;
  std::unique_ptr<GameRuntime> runtime;
  std::unique_ptr<Server> server;
  std::thread thread;

  // `paused`: the sim thread applies commands but never steps, so the state
  // only changes through what the server accepted
  TestServer(const std::string& name, RuntimeOptions ro, ServerOptions so) {
    dir = std::filesystem::temp_directory_path() /
          ("jenga_" + name + "_" + std::to_string(::getpid()));
    ro.sessions_dir = dir.string();
    runtime = std::make_unique<GameRuntime>(default_arm_model(), default_scene_def(), ro);
    so.port = 0;
    server = std::make_unique<Server>(*runtime, so);
    if (server->bind() <= 0) throw std::runtime_error("test server: bind failed");
    runtime->start();
    thread = std::thread([this] { server->listen(); });
    // ready when it answers (the listen thread may not have started yet)
    httplib::Client c("127.0.0.1", server->port());
    for (int i = 0; i < 500 && !c.Get("/api/state"); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ~TestServer() {
    server->stop();
    if (thread.joinable()) thread.join();
    runtime->stop();
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  int port() const { return server->port(); }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", server->port());
    c.set_read_timeout(20, 0);
    return c;
  }
};

// small-tower defaults shared by the web tests
inline RuntimeOptions small_runtime() {
  RuntimeOptions ro;
  ro.levels = 4;
  ro.stream_width = 320;
  ro.stream_height = 240;
  return ro;
}

// what came back on a raw connection
struct RawAnswer {
  bool connected = false;
  bool timed_out = false;
  std::string bytes;  // everything the server sent until it closed
  int status = 0;     // of the first response; 0 when there was none
  std::string body;   // of the first response (by Content-Length)
  std::string head;   // status line and headers of the first response
  std::string after;  // what came after the first response (a second answer?)
};

// a connection to the test server on loopback; -1 if it cannot be made
inline int connect_local(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    if (fd >= 0) ::close(fd);
    return -1;
  }
  return fd;
}

// parses the first response out of `a.bytes`
inline void parse_first_response(RawAnswer& a) {
  const size_t end = a.bytes.find("\r\n\r\n");
  if (a.bytes.rfind("HTTP/1.", 0) != 0 || end == std::string::npos) return;
  a.head = a.bytes.substr(0, end);
  a.status = std::atoi(a.bytes.c_str() + 9);
  size_t length = 0;
  std::string lower = a.head;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const size_t cl = lower.find("\r\ncontent-length:");
  if (cl != std::string::npos) length = std::strtoul(a.head.c_str() + cl + 17, nullptr, 10);
  a.body = a.bytes.substr(end + 4, length);
  if (end + 4 + length < a.bytes.size()) a.after = a.bytes.substr(end + 4 + length);
}

// sends `request` as is on a fresh connection and reads until the server
// closes (or `timeout` passes without a byte). `half_close`: then closes the
// sending side, so a server waiting for more of the request sees its end;
// without it the connection stays open as a pipelining client's would.
inline RawAnswer raw_exchange(int port, const std::string& request,
                              std::chrono::milliseconds timeout = std::chrono::seconds(8),
                              bool half_close = true) {
  RawAnswer a;
  const int fd = connect_local(port);
  if (fd < 0) return a;
  a.connected = true;
  size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may refuse and close mid-request
    sent += static_cast<size_t>(n);
  }
  if (half_close) ::shutdown(fd, SHUT_WR);
  char buf[16384];
  while (true) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) {
      a.timed_out = true;
      break;
    }
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    a.bytes.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  parse_first_response(a);
  return a;
}

// JSON of a GET (status into *status), and of a POST
inline nlohmann::json get_json(const TestServer& s, const std::string& path, int* status = nullptr) {
  auto r = s.client().Get(path);
  if (!r) return nlohmann::json();
  if (status) *status = r->status;
  return nlohmann::json::parse(r->body, nullptr, false);
}

inline std::pair<int, nlohmann::json> post_json(const TestServer& s, const std::string& path, const std::string& body) {
  auto r = s.client().Post(path, body, "application/json");
  if (!r) return {0, nlohmann::json()};
  return {r->status, nlohmann::json::parse(r->body, nullptr, false)};
}

inline std::string code_of(const nlohmann::json& body) { return body.contains("error") ? body["error"].value("code", "") : ""; }

// the first part of a picture stream: its X-Frame-Id (0 when none came)
// a picture stream's frame: its id and its JPEG
struct StreamFrame {
  uint64_t id = 0;
  std::string jpeg;
};

// a picture stream on a connection of its own, read frame by frame
class StreamReader {
 public:
  StreamReader(int port, const std::string& path) : fd_(connect_local(port)) {
    if (fd_ < 0) return;
    const std::string req = "GET " + path + " HTTP/1.1\r\nHost: x\r\n\r\n";
    ::send(fd_, req.data(), req.size(), MSG_NOSIGNAL);
  }
  ~StreamReader() {
    if (fd_ >= 0) ::close(fd_);
  }
  StreamReader(const StreamReader&) = delete;
  StreamReader& operator=(const StreamReader&) = delete;
  // the next frame; nullopt when the stream ends or stalls 10 s
  std::optional<StreamFrame> next() {
    static const std::regex part("Content-Length: ([0-9]+)\r\nX-Frame-Id: ([0-9]+)\r\n\r\n");
    char buf[8192];
    while (fd_ >= 0) {
      std::smatch m;
      if (std::regex_search(got_, m, part)) {
        const size_t begin = static_cast<size_t>(m.position(0) + m.length(0));
        const size_t length = std::stoull(m[1]);
        if (got_.size() >= begin + length) {
          StreamFrame f{std::stoull(m[2]), got_.substr(begin, length)};
          got_.erase(0, begin + length);
          return f;
        }
      }
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 10000 * kSlowdown) <= 0) break;
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      got_.append(buf, static_cast<size_t>(n));
    }
    return std::nullopt;
  }

 private:
  int fd_ = -1;
  std::string got_;
};

inline uint64_t first_frame_id(int port, const std::string& path) {
  StreamReader stream(port, path);
  const auto frame = stream.next();
  return frame ? frame->id : 0;
}

}  // namespace jenga::web::testing
