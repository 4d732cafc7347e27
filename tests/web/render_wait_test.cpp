// /frame.jpg and /frame.png never wait forever: with no render thread to
// draw the picture (the runtime never started, or its render thread ended
// when the frame hub closed) they answer 503 render_unavailable at once,
// rather than leaving the HTTP thread on a future nobody will fulfil.
#include <gtest/gtest.h>

#include "tests/web/test_server.h"

namespace jenga::web {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// an answer that does not wait for a render comes this fast even on a loaded
// machine; far under the client's 20 s read timeout (a hang) and the render
// wait's bound is not what answers here either
constexpr auto kPrompt = std::chrono::milliseconds(1500);

std::string error_code(const httplib::Result& r) {
  if (!r) return "no answer";
  const json j = json::parse(r->body, nullptr, false);
  if (j.is_discarded() || !j.contains("error")) return "not a JSON error: " + r->body.substr(0, 80);
  EXPECT_TRUE(j["error"]["message"].is_string());
  return j["error"]["code"];
}

// a Server on a runtime whose threads were never started
struct UnstartedServer {
  std::filesystem::path dir = std::filesystem::temp_directory_path() /
                              ("jenga_render_wait_test_" + std::to_string(::getpid()));
  std::unique_ptr<GameRuntime> runtime;
  std::unique_ptr<Server> server;
  std::thread thread;
  UnstartedServer() {
    RuntimeOptions ro = testing::small_runtime();
    ro.sessions_dir = dir.string();
    runtime = std::make_unique<GameRuntime>(default_arm_model(), default_scene_def(), ro);
    ServerOptions so;
    so.port = 0;
    server = std::make_unique<Server>(*runtime, so);
    if (server->bind() <= 0) throw std::runtime_error("bind failed");
    thread = std::thread([this] { server->listen(); });
    httplib::Client c("127.0.0.1", server->port());
    for (int i = 0; i < 500 && !c.Get("/api/state"); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ~UnstartedServer() {
    server->stop();
    thread.join();
    runtime->stop();
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

TEST(RenderWait, NoRenderThreadAnswers503) {
  UnstartedServer s;
  httplib::Client c("127.0.0.1", s.server->port());
  c.set_read_timeout(20, 0);
  for (const char* path : {"/frame.jpg", "/frame.png"}) {
    const auto t0 = Clock::now();
    const auto r = c.Get(path);
    ASSERT_TRUE(r) << path << ": no answer";
    EXPECT_EQ(r->status, 503) << path;
    EXPECT_EQ(error_code(r), "render_unavailable") << path;
    EXPECT_LT(Clock::now() - t0, kPrompt) << path;
  }
  // the rest of the API does not need the render thread
  const auto state = c.Get("/api/state");
  ASSERT_TRUE(state);
  EXPECT_EQ(state->status, 200);
}

TEST(RenderWait, RenderThreadEndsWithTheFrameHub) {
  testing::TestServer s("render_wait_test", testing::small_runtime(), ServerOptions{});
  auto c = s.client();
  const auto before = c.Get("/frame.jpg?width=64&height=48");
  ASSERT_TRUE(before);
  ASSERT_EQ(before->status, 200) << "the renderer is needed for this test";
  // what Server::stop() does first: the render thread leaves its loop (it
  // used to go on, spinning, until the runtime stopped) and refuses jobs
  s.runtime->frames().close();
  const auto t0 = Clock::now();
  const auto r = c.Get("/frame.png?width=64&height=48");
  ASSERT_TRUE(r) << "no answer";
  EXPECT_EQ(r->status, 503);
  EXPECT_EQ(error_code(r), "render_unavailable");
  // at worst a job queued as the loop ended, failed by it: within a frame's time
  EXPECT_LT(Clock::now() - t0, kPrompt);
}

}  // namespace
}  // namespace jenga::web
