// The web server under load on loopback (issue 7). Two runs of the same
// autoplay game (same seed), each `duration` long with a steady REST rate:
//   A: no viewers (the anchor);
//   B: `viewers` concurrent MJPEG viewers.
// Printed: the simulation's real-time factor in each (target: B within 5 %
// of A), frames per second each viewer received in B (target >= 25), REST
// latency p50/p99 in each (target p99 <= 50 ms); then `cycles` viewer
// connect/disconnect cycles and the process's threads and RSS before and
// after (target: no growth).
//   web_load_bench [--duration S] [--viewers N] [--rest-rate R] [--cycles C] [--levels L]
// the project's headers (Eigen) before httplib's, whose system headers leave
// macros that break Eigen's
#include "bench/machine.h"
#include "robots/model_io.h"
#include "web/server.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace jenga;
using namespace jenga::web;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

struct Args {
  double duration = 60;  // s per run
  int viewers = 16;
  double rest_rate = 20;  // requests per second
  int cycles = 200;
  int levels = 18;
  uint64_t seed = 1;
};

// "Threads:" and "VmRSS:" (kB) of this process
std::pair<int, long> threads_and_rss() {
  std::ifstream in("/proc/self/status");
  int threads = 0;
  long rss = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Threads:", 0) == 0) threads = std::stoi(line.substr(8));
    if (line.rfind("VmRSS:", 0) == 0) rss = std::stol(line.substr(6));
  }
  return {threads, rss};
}

int connect_loopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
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

// one MJPEG viewer: reads the stream until `stop`, counting whole JPEG parts
struct Viewer {
  std::atomic<long> frames{0};
  std::atomic<bool> refused{false};

  void run(int port, const std::atomic<bool>& stop) {
    const int fd = connect_loopback(port);
    if (fd < 0) {
      refused = true;
      return;
    }
    const std::string req = "GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
    std::string buf;
    char chunk[65536];
    bool head_seen = false;
    while (!stop) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 200) <= 0) continue;
      const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
      if (n <= 0) break;
      buf.append(chunk, static_cast<size_t>(n));
      if (!head_seen) {
        if (buf.rfind("HTTP/1.1 200", 0) != 0 && buf.size() >= 12) {
          refused = true;
          break;
        }
        const size_t end = buf.find("\r\n\r\n");
        if (end == std::string::npos) continue;
        head_seen = true;
        buf.erase(0, end + 4);
      }
      // count parts by their Content-Length header (chunk framing in between
      // is skipped over: only the part headers are searched for)
      while (true) {
        const size_t at = buf.find("Content-Length: ");
        if (at == std::string::npos) break;
        const size_t eol = buf.find("\r\n\r\n", at);
        if (eol == std::string::npos) break;
        const size_t len = std::strtoul(buf.c_str() + at + 16, nullptr, 10);
        if (buf.size() < eol + 4 + len) break;
        ++frames;
        buf.erase(0, eol + 4 + len);
      }
      if (buf.size() > (1u << 22)) buf.erase(0, buf.size() - 1024);
    }
    ::close(fd);
  }
};

struct RunResult {
  double rtf = 0;
  double sim_seconds = 0, wall_seconds = 0;
  std::vector<double> viewer_fps;
  int refused_viewers = 0;
  std::vector<double> latencies_ms;
  int rest_errors = 0;
  int turns = 0;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

double sim_time(httplib::Client& c) {
  auto r = c.Get("/api/state");
  if (!r || r->status != 200) return -1;
  return json::parse(r->body)["sim_time"].get<double>();
}

RunResult run(const Args& args, int viewers, const std::string& sessions) {
  RuntimeOptions ro;
  ro.levels = args.levels;
  ro.seed = args.seed;
  ro.mode = game::Mode::kAutoplay;
  ro.sessions_dir = sessions;
  GameRuntime runtime(default_arm_model(), default_scene_def(), ro);
  ServerOptions so;
  so.port = 0;
  Server server(runtime, so);
  if (server.bind() <= 0) throw std::runtime_error("bind failed");
  runtime.start();
  std::thread listener([&] { server.listen(); });
  httplib::Client c("127.0.0.1", server.port());
  while (!c.Get("/api/state")) std::this_thread::sleep_for(std::chrono::milliseconds(10));

  RunResult out;
  std::atomic<bool> stop{false};
  std::vector<std::unique_ptr<Viewer>> vs;
  std::vector<std::thread> threads;
  for (int i = 0; i < viewers; ++i) {
    vs.push_back(std::make_unique<Viewer>());
    threads.emplace_back([&, v = vs.back().get()] { v->run(server.port(), stop); });
  }
  // REST at a steady rate from two clients (a slow answer delays only its own client)
  std::mutex lat_mutex;
  std::atomic<int> rest_errors{0};
  const int kRestClients = 2;
  for (int k = 0; k < kRestClients; ++k)
    threads.emplace_back([&, k] {
      httplib::Client rc("127.0.0.1", server.port());
      rc.set_keep_alive(true);
      const auto period = std::chrono::duration<double>(kRestClients / args.rest_rate);
      auto next =
          Clock::now() + std::chrono::duration_cast<Clock::duration>(period * k / kRestClients);
      for (int i = 0; !stop; ++i) {
        std::this_thread::sleep_until(next);
        next += std::chrono::duration_cast<Clock::duration>(period);
        const std::string path = i % 2 ? "/api/state"
                                       : "/api/pick?x=" + std::to_string(300 + (i * 37) % 360) +
                                             "&y=" + std::to_string(100 + (i * 53) % 340);
        const auto t0 = Clock::now();
        auto r = rc.Get(path.c_str());
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        if (!r || r->status != 200) {
          ++rest_errors;
          continue;
        }
        std::lock_guard lock(lat_mutex);
        out.latencies_ms.push_back(ms);
      }
    });

  // measure after a second of warm-up: the game's first publishes, viewers connected
  std::this_thread::sleep_for(std::chrono::seconds(1));
  std::vector<long> frames0;
  for (auto& v : vs) frames0.push_back(v->frames.load());
  const double sim0 = sim_time(c);
  const auto wall0 = Clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(args.duration));
  const double sim1 = sim_time(c);
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  for (size_t i = 0; i < vs.size(); ++i) {
    out.viewer_fps.push_back(static_cast<double>(vs[i]->frames.load() - frames0[i]) / wall);
    out.refused_viewers += vs[i]->refused ? 1 : 0;
  }
  auto st = c.Get("/api/state");
  if (st && st->status == 200) out.turns = json::parse(st->body)["turns"];
  stop = true;
  for (auto& t : threads) t.join();
  server.stop();
  listener.join();
  runtime.stop();
  out.sim_seconds = sim1 - sim0;
  out.wall_seconds = wall;
  out.rtf = out.sim_seconds / wall;
  out.rest_errors = rest_errors;
  return out;
}

struct CycleResult {
  int threads_before = 0, threads_after = 0;
  long rss_before = 0, rss_after = 0;
  int streams_after = 0;
  int failed = 0;
  int refused = 0;  // of the failed: answered 503 (too many streams)
};

// viewers that connect, read their first frame and leave, one after another
CycleResult cycles(const Args& args, const std::string& sessions) {
  RuntimeOptions ro;
  ro.levels = args.levels;
  ro.seed = args.seed;
  ro.sessions_dir = sessions;
  GameRuntime runtime(default_arm_model(), default_scene_def(), ro);
  ServerOptions so;
  so.port = 0;
  Server server(runtime, so);
  if (server.bind() <= 0) throw std::runtime_error("bind failed");
  runtime.start();
  std::thread listener([&] { server.listen(); });
  httplib::Client c("127.0.0.1", server.port());
  while (!c.Get("/api/state")) std::this_thread::sleep_for(std::chrono::milliseconds(10));

  int refused = 0;
  auto one_viewer = [&] {
    const int fd = connect_loopback(server.port());
    if (fd < 0) return false;
    const std::string req = "GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
    std::string got;
    char buf[65536];
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    while (Clock::now() < deadline && got.find("image/jpeg") == std::string::npos) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 200) <= 0) continue;
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      got.append(buf, static_cast<size_t>(n));
    }
    ::close(fd);
    if (got.find(" 503 ") != std::string::npos) ++refused;
    return got.find("image/jpeg") != std::string::npos;
  };
  auto settle = [&] {
    // the server notices a gone viewer when it next writes to it
    for (int i = 0; i < 100 && server.active_streams() > 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  };

  CycleResult out;
  // a first round so that lazily made things (renderer, thread pool, buffers) exist
  for (int i = 0; i < 10; ++i) out.failed += one_viewer() ? 0 : 1;
  settle();
  std::tie(out.threads_before, out.rss_before) = threads_and_rss();
  // one viewer at a time: each connects once the one before is gone
  for (int i = 0; i < args.cycles; ++i) {
    out.failed += one_viewer() ? 0 : 1;
    settle();
  }
  std::tie(out.threads_after, out.rss_after) = threads_and_rss();
  out.streams_after = server.active_streams();
  out.refused = refused;
  server.stop();
  listener.join();
  runtime.stop();
  return out;
}

void print_run(const char* name, const RunResult& r) {
  std::printf("%-22s RTF %.3f (%.1f s simulated in %.1f s), %d turns\n", name, r.rtf, r.sim_seconds,
              r.wall_seconds, r.turns);
  std::printf("%-22s REST %zu answers, %d errors: p50 %.2f ms, p99 %.2f ms, max %.2f ms\n", "",
              r.latencies_ms.size(), r.rest_errors, percentile(r.latencies_ms, 0.5),
              percentile(r.latencies_ms, 0.99), percentile(r.latencies_ms, 1.0));
  if (!r.viewer_fps.empty()) {
    const auto [lo, hi] = std::minmax_element(r.viewer_fps.begin(), r.viewer_fps.end());
    double sum = 0;
    for (double f : r.viewer_fps) sum += f;
    std::printf("%-22s viewers %zu (%d refused): fps min %.1f, mean %.1f, max %.1f\n", "",
                r.viewer_fps.size(), r.refused_viewers, *lo,
                sum / static_cast<double>(r.viewer_fps.size()), *hi);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--duration" && has_value) {
      args.duration = std::atof(argv[++i]);
    } else if (a == "--viewers" && has_value) {
      args.viewers = std::atoi(argv[++i]);
    } else if (a == "--rest-rate" && has_value) {
      args.rest_rate = std::atof(argv[++i]);
    } else if (a == "--cycles" && has_value) {
      args.cycles = std::atoi(argv[++i]);
    } else if (a == "--levels" && has_value) {
      args.levels = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: web_load_bench [--duration S] [--viewers N] [--rest-rate R] "
                   "[--cycles C] [--levels L]\n(unknown or incomplete argument: %s)\n",
                   a.c_str());
      return 2;
    }
  }
  if (!(args.duration > 0) || args.viewers < 0 || !(args.rest_rate > 0) || args.cycles < 0 ||
      args.levels < 3) {
    std::fprintf(stderr, "web_load_bench: duration and rest rate must be > 0, levels >= 3\n");
    return 2;
  }
  const std::string sessions =
      (std::filesystem::temp_directory_path() / ("jenga_web_load_" + std::to_string(::getpid())))
          .string();

  std::printf("web_load_bench on %s\n", bench::machine_description().c_str());
  std::printf("autoplay, %d levels, seed %llu; %.0f s per run; REST %.0f/s (state and pick)\n\n",
              args.levels, static_cast<unsigned long long>(args.seed), args.duration,
              args.rest_rate);
  const RunResult a = run(args, 0, sessions);
  print_run("A: no viewers", a);
  const RunResult b = run(args, args.viewers, sessions);
  print_run(("B: " + std::to_string(args.viewers) + " viewers").c_str(), b);
  const double rtf_change = a.rtf > 0 ? (b.rtf - a.rtf) / a.rtf : 0;
  const double min_fps =
      b.viewer_fps.empty() ? 0 : *std::min_element(b.viewer_fps.begin(), b.viewer_fps.end());
  const double p99 = std::max(percentile(a.latencies_ms, 0.99), percentile(b.latencies_ms, 0.99));
  const CycleResult c = cycles(args, sessions);
  std::printf(
      "\n%d viewer connect/disconnect cycles (%d without a frame, %d of them 503): threads %d -> "
      "%d, "
      "RSS %ld -> %ld kB (%+ld kB), streams open after: %d\n",
      args.cycles, c.failed, c.refused, c.threads_before, c.threads_after, c.rss_before,
      c.rss_after, c.rss_after - c.rss_before, c.streams_after);
  std::printf(
      "\ntargets: RTF B vs A %+.1f %% (within 5 %%: %s); every viewer >= 25 fps: %s (min %.1f); "
      "REST p99 <= 50 ms: %s (%.2f ms); no thread growth: %s\n",
      100 * rtf_change, std::abs(rtf_change) <= 0.05 ? "yes" : "NO", min_fps >= 25 ? "yes" : "NO",
      min_fps, p99 <= 50 ? "yes" : "NO", p99, c.threads_after == c.threads_before ? "yes" : "NO");
  std::error_code ec;
  std::filesystem::remove_all(sessions, ec);
  return 0;
}
