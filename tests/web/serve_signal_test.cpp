// jenga serve as a user stops it: SIGTERM (a service manager) or SIGINT
// (Ctrl-C) ends the process cleanly, exit code 0, within a couple of seconds
// (app/cmd_serve.cpp: a thread in sigwait() calls Server::stop()).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <future>
#include <regex>

#include "tests/web/test_server.h"
#include "web/session_export.h"

namespace jenga::web {
namespace {

// Server::stop() returns within a second (DESIGN.md); the rest is margin for
// a loaded machine, still far from "it never exits"
constexpr auto kExitWithin = std::chrono::seconds(5);
// the binary starts (one small game, a renderer) well within this
constexpr auto kStartWithin = std::chrono::seconds(30);

struct Served {
  pid_t pid = -1;
  int port = 0;
};

// starts `jenga serve --port 0` and reads the port from its first line
Served start_serve(const std::filesystem::path& sessions) {
  int out[2];
  if (::pipe(out) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    ::close(out[0]);
    ::close(out[1]);
    const std::string dir = sessions.string();
    ::execl(JENGA_BIN, JENGA_BIN, "serve", "--port", "0", "--levels", "4", "--stream-size",
            "320x240", "--sessions", dir.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(out[1]);
  Served s;
  s.pid = pid;
  std::string line;
  const auto deadline = std::chrono::steady_clock::now() + kStartWithin;
  char c = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{out[0], POLLIN, 0};
    if (::poll(&p, 1, 1000) <= 0) continue;
    if (::read(out[0], &c, 1) != 1 || c == '\n') break;
    line += c;
  }
  ::close(out[0]);
  std::smatch m;
  if (std::regex_search(line, m, std::regex(R"(:(\d+)  \(Ctrl-C stops\))")))
    s.port = std::stoi(m[1]);
  return s;
}

// the exit status, or nullopt if the process has not exited within `within`
std::optional<int> wait_exit(pid_t pid, std::chrono::seconds within) {
  auto waited = std::async(std::launch::async, [pid] {
    int status = 0;
    return ::waitpid(pid, &status, 0) == pid ? status : -1;
  });
  if (waited.wait_for(within) == std::future_status::ready) return waited.get();
  ::kill(pid, SIGKILL);  // the test fails; don't leave the process behind
  waited.wait();
  return std::nullopt;
}

class ServeSignal : public ::testing::TestWithParam<int> {};

TEST_P(ServeSignal, StopsCleanly) {
  const int sig = GetParam();
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("jenga_serve_signal_test_" + std::to_string(::getpid()) + "_" + std::to_string(sig));
  const Served s = start_serve(dir);
  ASSERT_GT(s.pid, 0);
  if (s.port <= 0) {
    ::kill(s.pid, SIGKILL);
    wait_exit(s.pid, kExitWithin);
    FAIL() << "jenga serve did not say its port";
  }
  // serving (not just bound): the signal comes while listen() runs
  httplib::Client c("127.0.0.1", s.port);
  c.set_read_timeout(10, 0);
  const auto state = c.Get("/api/state");
  ASSERT_TRUE(state);
  EXPECT_EQ(state->status, 200);

  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(s.pid, sig), 0);
  const auto status = wait_exit(s.pid, kExitWithin);
  ASSERT_TRUE(status) << "jenga serve did not exit within " << kExitWithin.count() << " s";
  EXPECT_TRUE(WIFEXITED(*status)) << "ended by signal "
                                  << (WIFSIGNALED(*status) ? WTERMSIG(*status) : 0);
  if (WIFEXITED(*status)) {
    EXPECT_EQ(WEXITSTATUS(*status), 0);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, kExitWithin);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

// kill -9 in the middle of a turn: nothing is cleaned up, and the session
// file still plays and exports up to the last frame written, marked as cut;
// the next server lists it
TEST(ServeKill, AKillMidTurnLeavesASessionThatExportsUpToItsLastFrame) {
  const auto dir = std::filesystem::temp_directory_path() / ("jenga_serve_kill_test_" + std::to_string(::getpid()));
  Served s = start_serve(dir);
  ASSERT_GT(s.pid, 0);
  ASSERT_GT(s.port, 0);
  httplib::Client c("127.0.0.1", s.port);
  c.set_read_timeout(10, 0);
  auto state = c.Get("/api/state");
  ASSERT_TRUE(state);
  nlohmann::json j = nlohmann::json::parse(state->body);
  const std::string session = j["session"];
  int block = -1;
  for (const auto& b : j["tower"])
    if (b.value("legal", false)) {
      block = b["id"];
      break;
    }
  ASSERT_GE(block, 0);
  const auto sel = c.Post("/api/select", "{\"block\":" + std::to_string(block) + "}", "application/json");
  ASSERT_TRUE(sel);
  ASSERT_EQ(sel->status, 202) << sel->body;
  // well into the turn: the arms move
  double sim = 0;
  for (int i = 0; i < 200 && sim < 2.5; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (auto r = c.Get("/api/state")) sim = nlohmann::json::parse(r->body)["sim_time"].get<double>();
  }
  ASSERT_GE(sim, 2.5);
  ASSERT_EQ(::kill(s.pid, SIGKILL), 0);
  ASSERT_TRUE(wait_exit(s.pid, kExitWithin));

  const game::Session cut = game::read_session((dir / session).string(), /*allow_truncated=*/true);
  EXPECT_FALSE(cut.complete);
  ASSERT_FALSE(cut.motion.empty());
  EXPECT_GE(static_cast<double>(cut.motion.back().to_step) * 0.002, 1.0);
  ExportOptions o;
  o.width = 160;
  o.height = 96;
  o.fps = 10;
  const auto out = dir / "cut.mp4";
  const ExportResult r = export_session(cut, default_arm_model(), default_scene_def(), out.string(), o);
  EXPECT_TRUE(r.cut);
  EXPECT_EQ(r.frames, static_cast<int64_t>(std::floor(r.plan.session_s * 10 + 1e-6)));
  EXPECT_TRUE(std::filesystem::exists(out));

  // the next server on the same folder lists it, cut
  s = start_serve(dir);
  ASSERT_GT(s.port, 0);
  httplib::Client c2("127.0.0.1", s.port);
  c2.set_read_timeout(10, 0);
  const auto list = c2.Get("/api/sessions");
  ASSERT_TRUE(list);
  bool listed = false;
  const nlohmann::json sessions = nlohmann::json::parse(list->body)["sessions"];
  for (const auto& e : sessions)
    if (e["id"] == session) {
      listed = true;
      EXPECT_EQ(e["state"], "cut");
    }
  EXPECT_TRUE(listed) << session << " not in " << list->body;
  ::kill(s.pid, SIGTERM);
  wait_exit(s.pid, kExitWithin);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

INSTANTIATE_TEST_SUITE_P(Signals, ServeSignal, ::testing::Values(SIGTERM, SIGINT),
                         [](const auto& info) {
                           return info.param == SIGTERM ? "SIGTERM" : "SIGINT";
                         });

}  // namespace
}  // namespace jenga::web
