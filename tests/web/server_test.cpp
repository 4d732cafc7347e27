// API tests of the server: a real runtime (physics, renderer) on a small
// tower, the server bound to any free port, an httplib client.
#include "web/server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "robots/model_io.h"

namespace jenga::web {
namespace {

using nlohmann::json;

class ServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::filesystem::temp_directory_path() / ("jenga_server_test_" + std::to_string(::getpid()));
    RuntimeOptions ro;
    ro.levels = 4;
    ro.sessions_dir = dir_.string();
    ro.stream_width = 320;
    ro.stream_height = 240;
    runtime_ = new GameRuntime(default_arm_model(), default_scene_def(), ro);
    ServerOptions so;
    so.port = 0;
    so.max_streams = 3;
    so.max_payload = 8 * 1024;
    server_ = new Server(*runtime_, so);
    ASSERT_GT(server_->bind(), 0);
    runtime_->start();
    thread_ = new std::thread([] { server_->listen(); });
    // ready when it answers
    httplib::Client c("127.0.0.1", server_->port());
    for (int i = 0; i < 200 && !c.Get("/api/state"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  static void TearDownTestSuite() {
    const auto t0 = std::chrono::steady_clock::now();
    server_->stop();
    thread_->join();
    runtime_->stop();
    stop_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // stop() with the runtime's threads: within a second, streams or not
    EXPECT_LT(stop_seconds_, 1.0);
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
    if (j.is_discarded() || !j.contains("error")) return "not a JSON error: " + r->body.substr(0, 80);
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
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"block":"seven"})", "application/json")), "bad_request");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"block":999})", "application/json")), "unknown_block");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"block":-1})", "application/json")), "unknown_block");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"block":1e308})", "application/json")), "bad_request");
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"block":10})", "application/json")), "illegal");  // top level
  EXPECT_EQ(code_of(c.Post("/api/select", R"({"pixel":[5000, 3]})", "application/json")), "off_image");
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
  EXPECT_EQ(code_of(c.Post("/api/select", "{\"block\":\"\xff\xfe\"}", "application/json")), "bad_json");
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
  for (const char* path : {"/../CMakeLists.txt", "/%2e%2e/%2e%2e/etc/passwd", "/web/ui/", "/ui/", "/index.html/..",
                           "/nonexistent.js", "/api/nope"}) {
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
  EXPECT_EQ(code_of(c.Post("/api/camera", R"({"distance": -1})", "application/json")), "out_of_range");
  EXPECT_EQ(code_of(c.Post("/api/camera", R"({"azimuth": "left"})", "application/json")), "bad_request");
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
  EXPECT_EQ(code_of(c.Post("/api/game", R"({"levels":"many"})", "application/json")), "bad_request");
}

}  // namespace
}  // namespace jenga::web
