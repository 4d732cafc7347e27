// jenga serve as a user stops it: SIGTERM (a service manager) or SIGINT
// (Ctrl-C) ends the process cleanly, exit code 0, within a couple of seconds
// (app/cmd_serve.cpp: a thread in sigwait() calls Server::stop()).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <future>
#include <regex>

#include "tests/web/test_server.h"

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

INSTANTIATE_TEST_SUITE_P(Signals, ServeSignal, ::testing::Values(SIGTERM, SIGINT),
                         [](const auto& info) {
                           return info.param == SIGTERM ? "SIGTERM" : "SIGINT";
                         });

}  // namespace
}  // namespace jenga::web
