#include <optional>
#include <map>
#include <algorithm>
// API tests of the server: a real runtime (physics, renderer) on a small
// tower, the server bound to any free port, an httplib client.
#include "web/server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>

#include <set>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "robots/model_io.h"
#include "tests/web/test_server.h"

namespace jenga::web {
namespace {

using nlohmann::json;

class ServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::filesystem::temp_directory_path() /
           ("jenga_server_test_" + std::to_string(::getpid()));
    RuntimeOptions ro;
    ro.levels = 4;
    ro.sessions_dir = dir_.string();
    ro.stream_width = 320;
    ro.stream_height = 240;
    runtime_ = new GameRuntime(default_arm_model(), default_scene_def(), ro);
    ServerOptions so;
    so.port = 0;
    so.max_pictures = 3;
    so.max_payload = 8 * 1024;
    server_ = new Server(*runtime_, so);
    ASSERT_GT(server_->bind(), 0);
    runtime_->start();
    thread_ = new std::thread([] { server_->listen(); });
    // ready when it answers
    httplib::Client c("127.0.0.1", server_->port());
    for (int i = 0; i < 200 && !c.Get("/api/state"); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  static void TearDownTestSuite() {
    const auto t0 = std::chrono::steady_clock::now();
    server_->stop();
    thread_->join();
    runtime_->stop();
    stop_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // stop() with the runtime's threads: within a second, streams or not
    EXPECT_LT(stop_seconds_, 1.0 * testing::kSlowdown);
    delete thread_;
    delete server_;
    delete runtime_;
    std::filesystem::remove_all(dir_);
  }

  httplib::Client client() const {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(10, 0);
    return c;
  }
  // the error code of a JSON error body
  static std::string code_of(const httplib::Result& r) {
    if (!r) return "no answer";
    const json j = json::parse(r->body, nullptr, false);
    if (j.is_discarded() || !j.contains("error"))
      return "not a JSON error: " + r->body.substr(0, 80);
    EXPECT_TRUE(j["error"]["message"].is_string());
    return j["error"]["code"];
  }

  static inline std::filesystem::path dir_;
  static inline GameRuntime* runtime_ = nullptr;
  static inline Server* server_ = nullptr;
  static inline std::thread* thread_ = nullptr;
  static inline double stop_seconds_ = 0;
};

TEST_F(ServerTest, StateDescribesTheTowerAndArms) {
  auto r = client().Get("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  const json s = json::parse(r->body);
  EXPECT_EQ(s["tower"].size(), 12u);
  EXPECT_EQ(s["arms"].size(), 2u);
  EXPECT_EQ(s["arms"][0]["name"], "pusher");
  EXPECT_TRUE(s["tower"][0].contains("legal"));
  EXPECT_TRUE(s.contains("real_time_factor"));
  EXPECT_EQ(s["levels"], 4);
}

TEST_F(ServerTest, SelectValidatesItsInput) {
  auto c = client();
  EXPECT_EQ(code_of(c.Post("/api/select", "{not json", "application/json")), "bad_json");
  EXPECT_EQ(code_of(c.Post("/api/select", "[1,2]", "application/json")), "bad_json");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"block":"seven"})", "application/json")),
            "bad_request");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"block":999})", "application/json")),
            "unknown_block");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"block":-1})", "application/json")), "unknown_block");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"block":1e308})", "application/json")),
            "bad_request");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"block":10})", "application/json")),
            "illegal");  // top level
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"pixel":[5000, 3]})", "application/json")),
            "off_image");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"pixel":[1]})", "application/json")), "bad_request");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({})", "application/json")), "bad_request");
  auto r = c.Post("/api/select", R"({"block":10})", "application/json");
  EXPECT_EQ(r->status, 422);
}

TEST_F(ServerTest, HostileBodies) {
  auto c = client();
  std::string deep(200, '[');
  deep += std::string(200, ']');
  EXPECT_EQ(code_of(c.Post("/api/select", "{\"a\":" + deep + "}", "application/json")), "bad_json");
  EXPECT_EQ(code_of(c.Post("/api/select", "{\"block\":\"\xff\xfe\"}", "application/json")),
            "bad_json");
  const auto big = c.Post("/api/select", std::string(20000, ' '), "application/json");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  EXPECT_EQ(code_of(big), "payload_too_large");
}

TEST_F(ServerTest, GetWithABodyIsRefused) {
  httplib::Request req;
  req.method = "GET";
  req.path = "/api/state";
  req.body = "x=1";
  req.set_header("Content-Type", "text/plain");
  auto c = client();
  auto r = c.send(req);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(code_of(r), "body_on_get");
}

TEST_F(ServerTest, StaticFilesOnlyFromTheUi) {
  auto c = client();
  auto index = c.Get("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  EXPECT_NE(index->body.find("<html"), std::string::npos);
  EXPECT_EQ(c.Get("/app.js")->status, 200);
  for (const char* path : {"/../CMakeLists.txt", "/%2e%2e/%2e%2e/etc/passwd", "/web/ui/", "/ui/",
                           "/index.html/..", "/nonexistent.js", "/api/nope"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_EQ(code_of(r), "not_found") << path;
  }
}

TEST_F(ServerTest, PickAndCamera) {
  auto c = client();
  EXPECT_EQ(code_of(c.Get("/api/pick?x=abc&y=2")), "bad_request");
  EXPECT_EQ(code_of(c.Get("/api/pick?x=1")), "bad_request");
  EXPECT_EQ(code_of(c.Get("/api/pick?x=1e9&y=2")), "out_of_range");
  auto corner = c.Get("/api/pick?x=0.5&y=0.5");
  ASSERT_EQ(corner->status, 200);
  EXPECT_TRUE(json::parse(corner->body)["block"].is_null());  // the sky
  // the projected centre of block 0 is block 0 or one in front of it
  EXPECT_EQ(code_of(c.Post("/api/camera", R"({"distance": -1})", "application/json")),
            "out_of_range");
  EXPECT_EQ(code_of(c.Post("/api/camera", R"({"azimuth": "left"})", "application/json")),
            "bad_request");
  auto ok = c.Post("/api/camera", R"({"distance": 1.1})", "application/json");
  ASSERT_EQ(ok->status, 200);
  EXPECT_DOUBLE_EQ(json::parse(ok->body)["distance"].get<double>(), 1.1);
}

TEST_F(ServerTest, FramesAreImages) {
  auto c = client();
  auto jpg = c.Get("/frame.jpg?width=160&height=120");
  ASSERT_TRUE(jpg);
  ASSERT_EQ(jpg->status, 200);
  EXPECT_EQ(jpg->get_header_value("Content-Type"), "image/jpeg");
  EXPECT_EQ(static_cast<unsigned char>(jpg->body[0]), 0xFF);
  auto png = c.Get("/frame.png?width=160&height=120");
  ASSERT_EQ(png->status, 200);
  EXPECT_EQ(png->body.substr(1, 3), "PNG");
  EXPECT_EQ(code_of(c.Get("/frame.jpg?width=99999")), "out_of_range");
}

// opens a raw connection asking for a stream and reads the first bytes
int open_stream(int port, std::string& head) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  const std::string req = "GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ::send(fd, req.data(), req.size(), 0);
  char buf[512];
  const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
  head.assign(buf, n > 0 ? static_cast<size_t>(n) : 0);
  return fd;
}

TEST_F(ServerTest, StreamsAreCappedWith503AndFramesFlow) {
  std::vector<int> fds;
  for (int i = 0; i < 3; ++i) {
    std::string head;
    const int fd = open_stream(server_->port(), head);
    ASSERT_GE(fd, 0);
    EXPECT_NE(head.find("200"), std::string::npos) << head;
    EXPECT_NE(head.find("multipart/x-mixed-replace"), std::string::npos);
    fds.push_back(fd);
  }
  EXPECT_EQ(server_->active_streams(), 3);
  auto c = client();
  auto r = c.Get("/stream.mjpg");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503);
  EXPECT_EQ(code_of(r), "too_many_streams");
  // REST still answers while the streams hold their threads
  EXPECT_EQ(c.Get("/api/state")->status, 200);
  for (int fd : fds) ::close(fd);
  // the server notices the closed streams when it next writes a frame
  for (int i = 0; i < 300 && server_->active_streams() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server_->active_streams(), 0);
}

TEST_F(ServerTest, ConcurrentRequests) {
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (int t = 0; t < 6; ++t)
    threads.emplace_back([&] {
      auto c = client();
      for (int i = 0; i < 15; ++i) ok += c.Get("/api/state") && true;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), 90);
}

TEST_F(ServerTest, SessionsAreListedAndServed) {
  auto c = client();
  auto list = c.Get("/api/sessions");
  ASSERT_EQ(list->status, 200);
  const json l = json::parse(list->body)["sessions"];
  ASSERT_GE(l.size(), 1u);
  const std::string id = l[0]["id"];
  auto one = c.Get(("/api/sessions/" + id).c_str());
  ASSERT_EQ(one->status, 200);
  EXPECT_NE(one->body.find("\"type\":\"header\""), std::string::npos);
  // a decoded traversal no longer matches the route; a crafted id never names a path
  EXPECT_EQ(c.Get("/api/sessions/..%2F..%2Fetc%2Fpasswd")->status, 404);
  EXPECT_EQ(code_of(c.Get("/api/sessions/.hidden.jsonl")), "unknown_session");
  EXPECT_EQ(code_of(c.Get("/api/sessions/nope.jsonl")), "unknown_session");
}

TEST_F(ServerTest, NewGameValidates) {
  auto c = client();
  EXPECT_EQ(code_of(c.Post("/api/game", R"({"mode":"chess"})", "application/json")), "bad_mode");
  EXPECT_EQ(code_of(c.Post("/api/game", R"({"levels":0})", "application/json")), "out_of_range");
  EXPECT_EQ(code_of(c.Post("/api/game", R"({"levels":"many"})", "application/json")),
            "bad_request");
}

TEST_F(ServerTest, MoreWrongTypesAndNumbers) {
  auto c = client();
  const auto post = [&c](const char* path, const std::string& body) {
    return code_of(c.Post(path, body, "application/json"));
  };
  // numbers JSON allows but a double cannot hold, and tokens JSON does not have
  EXPECT_EQ(post("/api/select", R"({"block":1e999})"), "bad_json");
  EXPECT_EQ(post("/api/select", R"({"pixel":[NaN, 3]})"), "bad_json");
  EXPECT_EQ(post("/api/camera", R"({"azimuth":Infinity})"), "bad_json");
  EXPECT_EQ(post("/api/camera", R"({"azimuth":1e308})"), "out_of_range");
  EXPECT_EQ(post("/api/camera", R"({"target":[0,0,1e300]})"), "out_of_range");
  EXPECT_EQ(post("/api/camera", R"({"target":[0,0]})"), "bad_request");
  EXPECT_EQ(post("/api/select", R"({"block":3.0})"), "bad_request");
  EXPECT_EQ(post("/api/select", R"({"block":true})"), "bad_request");
  EXPECT_EQ(post("/api/select", R"({"block":null})"), "bad_request");
  EXPECT_EQ(post("/api/select", R"({"block":18446744073709551615})"), "unknown_block");
  EXPECT_EQ(post("/api/select", R"({"block":1,"pixel":[1,1]})"), "bad_request");
  EXPECT_EQ(post("/api/select", R"({"pixel":["a",1]})"), "bad_request");
  EXPECT_EQ(post("/api/select", R"({"pixel":[1,1]})"), "no_block");  // the sky in the corner
  EXPECT_EQ(post("/api/game", R"({"seed":-1})"), "out_of_range");
  EXPECT_EQ(post("/api/game", R"({"seed":1e30})"), "bad_request");
  EXPECT_EQ(post("/api/game", R"({"seed":9223372036854775808})"), "out_of_range");
  EXPECT_EQ(post("/api/game", R"({"levels":1000})"), "out_of_range");
  EXPECT_EQ(post("/api/game", R"({"mode":7})"), "bad_request");
  EXPECT_EQ(code_of(c.Get("/api/pick?x=NaN&y=2")), "bad_request");
  EXPECT_EQ(code_of(c.Get("/api/pick?x=inf&y=2")), "bad_request");
  EXPECT_EQ(code_of(c.Get("/api/pick?x=1e999&y=2")), "bad_request");
  EXPECT_EQ(code_of(c.Get("/api/pick?x=-1&y=2")), "out_of_range");
  EXPECT_EQ(code_of(c.Get("/frame.jpg?width=abc")), "bad_request");
  EXPECT_EQ(code_of(c.Get("/frame.jpg?height=8")), "out_of_range");
  EXPECT_EQ(code_of(c.Get("/frame.png?azimuth=NaN")), "bad_request");
  EXPECT_EQ(code_of(c.Get("/frame.png?distance=100")), "out_of_range");
}

TEST_F(ServerTest, ModeErrorListsEveryMode) {
  auto c = client();
  auto r = c.Post("/api/game", R"({"mode":"chess"})", "application/json");
  ASSERT_EQ(r->status, 422);
  const std::string msg = json::parse(r->body)["error"]["message"];
  // the modes the API describes are the modes the error names
  const json doc = server_->router().openapi();
  const json modes = doc["paths"]["/api/game"]["post"]["requestBody"]["content"]["application/json"]
                        ["schema"]["properties"]["mode"]["enum"];
  ASSERT_GE(modes.size(), 3u);
  for (const auto& m : modes) EXPECT_NE(msg.find(m.get<std::string>()), std::string::npos) << msg;
}

TEST_F(ServerTest, OversizedAndBadlyFramedBodies) {
  auto c = client();
  // a chunked body (past the payload limit)
  auto sent = std::make_shared<size_t>(0);
  auto r = c.Post(
      "/api/camera",
      [sent](size_t, httplib::DataSink& sink) {
        const std::string piece(1024, ' ');
        if (*sent >= 20 * 1024) {
          sink.done();
          return true;
        }
        *sent += piece.size();
        return sink.write(piece.data(), piece.size());
      },
      "application/json");
  // httplib 0.11.4 applies no payload limit to chunked bodies: they are refused
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 411);
  EXPECT_EQ(code_of(r), "length_required");
  const auto raw = [](const std::string& bytes) {
    return testing::raw_exchange(server_->port(), bytes);
  };
  auto a = raw(
      "POST /api/camera HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\nContent-Length: 3\r\n\r\n{}");
  EXPECT_EQ(a.status, 400);
  EXPECT_NE(a.body.find("bad_framing"), std::string::npos) << a.body;
  a =
      raw("POST /api/camera HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\nTransfer-Encoding: "
          "chunked\r\n\r\n0\r\n\r\n");
  EXPECT_NE(a.body.find("bad_framing"), std::string::npos) << a.body;
  a = raw("POST /api/camera HTTP/1.1\r\nHost: x\r\n\r\n{}");
  EXPECT_EQ(a.status, 411);
  EXPECT_NE(a.body.find("length_required"), std::string::npos) << a.body;
  a = raw("GET /api/state HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n");
  EXPECT_NE(a.body.find("body_on_get"), std::string::npos) << a.body;
  // a GET with Content-Length: 0 is a GET without a body
  a = raw("GET /api/state HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n");
  EXPECT_EQ(a.status, 200);
}

TEST_F(ServerTest, KeepAliveServesManyRequestsOnOneConnection) {
  // three pipelined requests on one connection, all answered
  const std::string one = "GET /api/sessions HTTP/1.1\r\nHost: x\r\n\r\n";
  const auto a = testing::raw_exchange(server_->port(), one + one + one);
  int answers = 0;
  for (size_t at = a.bytes.find("HTTP/1.1 200"); at != std::string::npos;
       at = a.bytes.find("HTTP/1.1 200", at + 1))
    ++answers;
  EXPECT_EQ(answers, 3);
}

// a server whose world stands still: commands change the state, time does not
class PausedServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    RuntimeOptions ro = testing::small_runtime();
    ro.paused = true;
    ServerOptions so;
    so.max_events = 2;
    server_ = new testing::TestServer("server_test_paused", ro, so);
  }
  static void TearDownTestSuite() { delete server_; }
  static json state() { return json::parse(server_->client().Get("/api/state")->body); }
  static inline testing::TestServer* server_ = nullptr;
};

TEST_F(PausedServerTest, EventsAreServerSentAndCapped) {
  // an SSE stream: a new game is announced on it
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(server_->port()));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  timeval patience{10, 0};  // a recv that waits longer fails the test instead of hanging it
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &patience, sizeof patience);
  const std::string req = "GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n";
  ::send(fd, req.data(), req.size(), 0);
  std::string got;
  char buf[4096];
  // the head first
  while (got.find("\r\n\r\n") == std::string::npos) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    ASSERT_GT(n, 0);
    got.append(buf, static_cast<size_t>(n));
  }
  EXPECT_NE(got.find("200"), std::string::npos);
  EXPECT_NE(got.find("text/event-stream"), std::string::npos);
  auto c = server_->client();
  // the other stream slot, then the cap
  httplib::Client second = server_->client();
  std::atomic<bool> stop{false};
  std::thread holder(
      [&] { second.Get("/api/events", [&](const char*, size_t) { return !stop.load(); }); });
  for (int i = 0; i < 500 && server_->server->active_streams() < 2; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  auto capped = c.Get("/api/events");
  ASSERT_TRUE(capped);
  EXPECT_EQ(capped->status, 503);
  ASSERT_EQ(c.Post("/api/game", R"({"levels":4,"seed":9})", "application/json")->status, 202);
  while (got.find("event: game") == std::string::npos) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    ASSERT_GT(n, 0) << got;
    got.append(buf, static_cast<size_t>(n));
  }
  EXPECT_NE(got.find("\"seed\":9"), std::string::npos) << got;
  ::close(fd);
  // the holder leaves at its next event
  stop = true;
  ASSERT_EQ(c.Post("/api/game", R"({"levels":4,"seed":1})", "application/json")->status, 202);
  holder.join();
}

TEST_F(PausedServerTest, BusyWhileATurnIsUnderWay) {
  auto c = server_->client();
  ASSERT_EQ(c.Post("/api/game", R"({"levels":8,"seed":3})", "application/json")->status, 202);
  // the new game is published when the sim thread applies the command
  json s;
  for (int i = 0; i < 500; ++i) {
    s = state();
    if (s["seed"] == 3 && s["turn"].is_null() && s["turns"] == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::vector<uint32_t> legal;
  for (const auto& b : s["tower"])
    if (b["legal"]) legal.push_back(b["id"]);
  ASSERT_GE(legal.size(), 3u);
  // block 10 (level 3, middle) first: the stacker can take it on this tower
  // (turn_test), not every block of the bottom levels
  const auto ten = std::find(legal.begin(), legal.end(), 10u);
  ASSERT_NE(ten, legal.end());
  std::iter_swap(legal.begin(), ten);
  auto r = c.Post("/api/select", json({{"block", legal[0]}}).dump(), "application/json");
  ASSERT_EQ(r->status, 202);
  EXPECT_EQ(json::parse(r->body)["block"], legal[0]);
  for (int i = 0; i < 500 && state()["turn"].is_null(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_FALSE(state()["turn"].is_null());
  // the world stands still, so the turn is under way for as long as we look:
  // one more block is queued behind it, a third selection is busy
  r = c.Post("/api/select", json({{"block", legal[1]}}).dump(), "application/json");
  ASSERT_EQ(r->status, 202);
  EXPECT_EQ(json::parse(r->body)["queued"], true);
  for (int i = 0; i < 500 && state()["next"].is_null(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  s = state();
  ASSERT_FALSE(s["next"].is_null());
  EXPECT_EQ(s["next"]["block"], legal[1]);
  EXPECT_EQ(s["next"]["phase"], "queued");
  EXPECT_EQ(s["can_queue"], false);
  r = c.Post("/api/select", json({{"block", legal[2]}}).dump(), "application/json");
  EXPECT_EQ(r->status, 409);
  EXPECT_EQ(json::parse(r->body)["error"]["code"], "busy");
  EXPECT_NE(json::parse(r->body)["error"]["message"].get<std::string>().find("queued"), std::string::npos);
  auto hover = c.Get(("/api/pick?x=1&y=1"));
  EXPECT_EQ(hover->status, 200);
}

// N threads read the state and pick while a turn runs (real time)
TEST(ServerLoadTest, ConcurrentReadsWhileATurnRuns) {
  testing::TestServer server("server_test_turn", testing::small_runtime(), ServerOptions{});
  auto c = server.client();
  const json s0 = json::parse(c.Get("/api/state")->body);
  uint32_t block = 0;
  for (const auto& b : s0["tower"])
    if (b["legal"]) block = b["id"];
  ASSERT_EQ(c.Post("/api/select", json({{"block", block}}).dump(), "application/json")->status,
            202);
  // the turn has begun once the sim thread took the command
  for (int i = 0; i < 1000 * testing::kSlowdown && json::parse(c.Get("/api/state")->body)["turn"].is_null(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_FALSE(json::parse(c.Get("/api/state")->body)["turn"].is_null());
  constexpr int kThreads = 6, kRequests = 40;
  std::atomic<int> ok{0}, bad{0}, busy{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      auto tc = server.client();
      double last_time = -1;
      for (int i = 0; i < kRequests; ++i) {
        if (i % 3 == 2) {
          auto r = tc.Get(
              ("/api/pick?x=" + std::to_string(100 + 10 * t) + "&y=" + std::to_string(60 + i))
                  .c_str());
          (r && r->status == 200 && json::parse(r->body).contains("block")) ? ++ok : ++bad;
        } else if (i % 10 == 9) {
          // a select during the turn is refused as busy (or, if it ended, judged)
          auto r = tc.Post("/api/select", json({{"block", block}}).dump(), "application/json");
          if (r && (r->status == 409 || r->status == 422 || r->status == 404)) {
            ++busy;
          } else {
            ++bad;
          }
        } else {
          auto r = tc.Get("/api/state");
          if (!r || r->status != 200) {
            ++bad;
            continue;
          }
          const json s = json::parse(r->body);
          // snapshots only move forward
          const double t_sim = s["sim_time"];
          (t_sim >= last_time) ? ++ok : ++bad;
          last_time = t_sim;
        }
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_EQ(ok.load() + busy.load(), kThreads * kRequests);
  int selects = 0;  // per thread: the loop's select slots
  for (int i = 0; i < kRequests; ++i) selects += (i % 3 != 2 && i % 10 == 9) ? 1 : 0;
  EXPECT_EQ(busy.load(), kThreads * selects);
}

// a game played until the tower falls: the player takes blocks so that a
// level is left on one edge block (the levels above then tip off), then every
// selection is refused with 409 tower_fallen and the game is unchanged
TEST(ServerFallTest, SelectionAfterAFallIsRefusedAsTowerFallen) {
  RuntimeOptions ro = testing::small_runtime();
  ro.levels = 8;
  ro.seed = 3;
  ro.real_time = false;  // as fast as the machine steps
  testing::TestServer server("server_test_fall", ro, ServerOptions{});
  auto c = server.client();
  auto state = [&] { return json::parse(c.Get("/api/state")->body); };
  // the legal block that leaves its level on one edge block if there is one,
  // else the middle of a full level, else any legal block
  std::set<uint32_t> refused;  // blocks the simulation refused this game
  auto choose = [&refused](const json& st) {
    std::map<int, std::vector<json>> levels;
    for (const auto& b : st["tower"])
      if (!b["level"].is_null()) levels[b["level"].get<int>()].push_back(b);
    std::optional<uint32_t> best;
    int rank = 3;
    for (const auto& [level, blocks] : levels)
      for (const json& b : blocks) {
        if (!b["legal"].get<bool>() || refused.count(b["id"].get<uint32_t>())) continue;
        int r = 2;
        if (blocks.size() == 2) {
          const json& other = blocks[0]["id"] == b["id"] ? blocks[1] : blocks[0];
          if (other["slot"].get<int>() != 1) r = 0;
        } else if (blocks.size() == 3 && b["slot"].get<int>() == 1) {
          r = 1;
        }
        if (r < rank) rank = r, best = b["id"].get<uint32_t>();
      }
    return best;
  };
  json s = state();
  for (int turn = 0; turn < 24 && !s["over"].get<bool>(); ++turn) {  // refusals count too
    const auto block = choose(s);
    ASSERT_TRUE(block.has_value()) << "no legal block on a standing tower";
    const auto answer = c.Post("/api/select", json({{"block", *block}}).dump(), "application/json");
    ASSERT_TRUE(answer);
    if (answer->status == 422) {
      // refused as the simulation decided (the stacker could not take it from
      // the state the select met, which depends on when it came): another
      refused.insert(*block);
      continue;
    }
    ASSERT_EQ(answer->status, 202) << answer->body;
    // the turn ends when the state counts it, or the selection is refused
    // (the block is then no longer legal); bounded: 2 minutes of wall time
    const auto turns = s["turns"].get<int>();
    for (int i = 0; i < 6000; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      s = state();
      if (s["turns"].get<int>() != turns) break;
      if (s["turn"].is_null() && i > 50) {
        bool still_legal = false;
        for (const auto& b : s["tower"])
          if (b["id"] == *block) still_legal = b["legal"].get<bool>();
        if (!still_legal) break;
      }
    }
  }
  ASSERT_TRUE(s["over"].get<bool>()) << "the tower still stands after 24 selections";
  const std::string hash = s["state_hash"];
  for (const auto& b : s["tower"]) EXPECT_FALSE(b["legal"].get<bool>());
  const auto r =
      c.Post("/api/select", json({{"block", s["tower"][0]["id"]}}).dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 409);
  EXPECT_EQ(json::parse(r->body)["error"]["code"], "tower_fallen");
  // nothing started: no turn, the same number of turns
  const json after = state();
  EXPECT_TRUE(after["turn"].is_null());
  EXPECT_EQ(after["turns"], s["turns"]);
  EXPECT_TRUE(after["over"].get<bool>());
}

}  // namespace
}  // namespace jenga::web
