// clang-format off
#include "bench/web_load_limits.h"  // the project's headers (Eigen) before the system's and httplib's
#include "bench/web_load_clients.h"

#include <malloc.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
// clang-format on

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdlib>
#include <map>

namespace jenga::bench {

namespace {

using namespace jenga::web;
using nlohmann::json;

constexpr double kFloodMaxTargetMs = 1000;  // every other client's answer within this
// cycles: what counts as no growth. Threads and descriptors come back
// exactly; malloc keeps some freed memory (arenas of threads that ended)
constexpr int kThreadMargin = 0, kFdMargin = 2;
constexpr long kRssMarginKb = 8 * 1024;

// ---- 3: half-open connections ----

struct Stalled {
  int fd = -1;
  Clock::time_point opened, answered, closed;
  std::string got;
  bool ended = false;
};

// what the stalled connections got, and how long until the server closed them
struct FloodResult {
  int opened = 0, failed = 0, refused = 0, held = 0, other = 0;
  std::vector<double> held_s, refused_s;  // from connect to the server's close
  std::map<std::string, int> answers;     // first line of what the held ones got
  std::vector<double> others_ms;          // the other client's GETs
  int others_failed = 0;
  int max_connections = 0;  // the server's count while they were open
  uint64_t server_refused = 0;
};

void classify(FloodResult& out, const Stalled& s) {
  const double t = std::chrono::duration<double>(s.closed - s.opened).count();
  if (s.got.find("too_many_connections") != std::string::npos) {
    ++out.refused;
    out.refused_s.push_back(t);
    return;
  }
  ++out.held;
  out.held_s.push_back(t);
  std::string line = s.got.empty() ? "(nothing)" : s.got.substr(0, s.got.find("\r\n"));
  // and the error's code, if the answer has one
  if (const size_t c = s.got.find("\"code\":\""); c != std::string::npos)
    line.append(" ").append(s.got, c + 8, s.got.find('"', c + 8) - (c + 8));
  ++out.answers[line];
}

// `n` stalled connections from 127.0.0.2; while they are open, GET /api/state
// from 127.0.0.1 every `period` on a new connection each. With `sustain_s`,
// every connection the server closes is opened again 100 ms later, for that long
FloodResult flood(Harness& h, int n, int requests, std::chrono::milliseconds period,
                  double sustain_s) {
  const std::string partial = "GET /api/state HTTP/1.1\r\nHost: x\r\n";
  FloodResult out;
  const uint64_t refused0 = h.server->refused_connections();
  std::vector<Stalled> conns(static_cast<size_t>(n));
  const auto open_one = [&](Stalled& s) {
    s = Stalled{};
    s.fd = connect_to(h.port(), "127.0.0.2");
    s.opened = Clock::now();
    ++out.opened;
    if (s.fd < 0 || ::send(s.fd, partial.data(), partial.size(), MSG_NOSIGNAL) !=
                        static_cast<ssize_t>(partial.size())) {
      ++out.failed;
      if (s.fd >= 0) ::close(s.fd);
      s.fd = -1;
      s.ended = true;
      s.closed = s.opened;
    }
  };
  for (auto& s : conns) open_one(s);
  const auto t0 = Clock::now();
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    std::vector<Clock::time_point> reopen(conns.size());
    while (!stop) {
      std::vector<pollfd> p;
      std::vector<size_t> which;
      const auto now = Clock::now();
      for (size_t i = 0; i < conns.size(); ++i) {
        if (!conns[i].ended) {
          p.push_back({conns[i].fd, POLLIN, 0});
          which.push_back(i);
        } else if (sustain_s > 0 && now - t0 < std::chrono::duration<double>(sustain_s) &&
                   now >= reopen[i]) {
          open_one(conns[i]);
        }
      }
      out.max_connections = std::max(out.max_connections, h.server->connections());
      if (p.empty()) {
        if (sustain_s <= 0 || now - t0 > std::chrono::duration<double>(sustain_s)) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      if (::poll(p.data(), p.size(), 20) <= 0) continue;
      for (size_t k = 0; k < p.size(); ++k) {
        if (!p[k].revents) continue;
        Stalled& s = conns[which[k]];
        char buf[4096];
        const ssize_t got = ::recv(s.fd, buf, sizeof buf, 0);
        if (got > 0) {
          if (s.got.empty()) s.answered = Clock::now();
          if (s.got.size() < 4096) s.got.append(buf, static_cast<size_t>(got));
          continue;
        }
        s.closed = Clock::now();
        s.ended = true;
        ::close(s.fd);
        s.fd = -1;
        classify(out, s);
        reopen[which[k]] = s.closed + std::chrono::milliseconds(100);
      }
    }
  });
  // the other client, meanwhile
  auto next = Clock::now();
  for (int i = 0; i < requests; ++i) {
    std::this_thread::sleep_until(next);
    next += period;
    httplib::Client c("127.0.0.1", h.port());
    c.set_read_timeout(10, 0);
    const auto a = Clock::now();
    auto r = c.Get("/api/state");
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - a).count();
    if (r && r->status == 200)
      out.others_ms.push_back(ms);
    else
      ++out.others_failed;
  }
  // the held ones close at the request deadline; wait for them (and the flood's end)
  const auto give_up =
      Clock::now() + std::chrono::seconds(15) + std::chrono::duration<double>(sustain_s);
  while (Clock::now() < give_up &&
         std::any_of(conns.begin(), conns.end(), [](const Stalled& s) { return !s.ended; }))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  stop = true;
  reader.join();
  for (auto& s : conns)
    if (!s.ended) {
      ++out.other;  // never closed by the server
      ::close(s.fd);
    }
  out.server_refused = h.server->refused_connections() - refused0;
  return out;
}

void print_flood(const Args& args, const FloodResult& burst, const FloodResult& sustained,
                 int per_address, int deadline_ms) {
  const auto held_times = [](const std::vector<double>& v) {
    if (v.empty()) return std::string("-");
    return fmt("%.2f / %.2f", *std::min_element(v.begin(), v.end()), percentile(v, 0.5)) +
           fmt(" / %.2f s", percentile(v, 1.0));
  };
  const auto answers = [](const FloodResult& f) {
    std::string s;
    for (const auto& [line, n] : f.answers)
      s += (s.empty() ? "" : ", ") + std::to_string(n) + "x " + line;
    return s.empty() ? std::string("-") : s;
  };
  const auto others = [](const FloodResult& f) {
    return fmt("%.1f / %.1f", percentile(f.others_ms, 0.5), percentile(f.others_ms, 0.99)) +
           fmt(" / %.0f ms", percentile(f.others_ms, 1.0));
  };
  const auto ok = [](const FloodResult& f) {
    return f.others_failed == 0 && percentile(f.others_ms, 1.0) <= kFloodMaxTargetMs;
  };
  Table t{{"", "burst: " + std::to_string(args.half_open) + " at once",
           "sustained " + fmt("%.0f s", args.flood) + " (re-opened 100 ms after each close)",
           "target / expected"},
          {"connections opened (connect failed)",
           std::to_string(burst.opened) + " (" + std::to_string(burst.failed) + ")",
           std::to_string(sustained.opened) + " (" + std::to_string(sustained.failed) + ")", ""},
          {"refused 503 too_many_connections", std::to_string(burst.refused),
           std::to_string(sustained.refused),
           "burst: " + std::to_string(std::max(0, args.half_open - per_address)) + " (cap " +
               std::to_string(per_address) + ")"},
          {"  their time to close, min / median / max", held_times(burst.refused_s),
           held_times(sustained.refused_s), ""},
          {"held (admitted)", std::to_string(burst.held), std::to_string(sustained.held), ""},
          {"  held until closed, min / median / max", held_times(burst.held_s),
           held_times(sustained.held_s), fmt("the request deadline, %.1f s", deadline_ms / 1000.0)},
          {"  what the held ones got", answers(burst), answers(sustained), ""},
          {"never closed by the server", std::to_string(burst.other),
           std::to_string(sustained.other), "0"},
          {"server's open connections, most", std::to_string(burst.max_connections),
           std::to_string(sustained.max_connections), ""},
          {"other client (127.0.0.1) GET /api/state",
           std::to_string(burst.others_ms.size()) + " answers, " +
               std::to_string(burst.others_failed) + " failed",
           std::to_string(sustained.others_ms.size()) + " answers, " +
               std::to_string(sustained.others_failed) + " failed",
           "none failed"},
          {"  latency p50 / p99 / max", others(burst), others(sustained), "every answer <= 1 s"},
          {"targets met", yes(ok(burst) && burst.other == 0),
           yes(ok(sustained) && sustained.other == 0), ""}};
  print_table(t);
}

// ---- 4: cycles ----

struct CycleResult {
  ProcessStats before, half, after;  // half: after half the cycles
  std::vector<double> first_ms, second_ms;  // create / close, or connect-to-first-frame / settle
  int failed = 0;
  int streams_checked = 0, streams_ended = 0;  // room cycles: a tab open as its room closes
  long rss_trimmed_kb = 0;  // after malloc_trim(0): what of the growth was free memory malloc held
  std::string extra;
};

std::string growth(const CycleResult& c) {
  return std::string(yes(c.after.threads - c.before.threads <= kThreadMargin)) + ", " +
         yes(c.after.fds - c.before.fds <= kFdMargin) + ", " +
         yes(c.after.rss_kb - c.before.rss_kb <= kRssMarginKb) +
         (c.failed ? " (cycles failed)" : "");
}

CycleResult room_cycles(Harness& h, int cycles) {
  CycleResult out;
  const auto one = [&](bool with_tab) {
    const auto t0 = Clock::now();
    const std::string id = h.create_room(json::object());
    const auto t1 = Clock::now();
    if (id.empty()) return false;
    std::unique_ptr<Tab> tab;
    if (with_tab) {
      TabOptions o;
      o.room = id;
      tab = std::make_unique<Tab>(h.port(), o);
      tab->open();
      const auto until = Clock::now() + std::chrono::seconds(5);
      while (tab->frames() == 0 && Clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const auto t2 = Clock::now();
    const bool closed = h.close_room(id);
    const auto t3 = Clock::now();
    out.first_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    out.second_ms.push_back(std::chrono::duration<double, std::milli>(t3 - t2).count());
    if (tab) {
      // the room's streams end with it
      ++out.streams_checked;
      const auto until = Clock::now() + std::chrono::seconds(2);
      while (!tab->ended() && Clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      out.streams_ended += tab->ended() ? 1 : 0;
      tab->close();
    }
    return closed;
  };
  for (int i = 0; i < 5; ++i) one(i == 0);  // lazily made things (the renderer's libraries, pools)
  out.first_ms.clear();
  out.second_ms.clear();
  out.streams_checked = out.streams_ended = 0;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  out.before = process_stats();
  for (int i = 0; i < cycles; ++i) {
    out.failed += one(i % 20 == 10) ? 0 : 1;
    if (i + 1 == cycles / 2) out.half = process_stats();
    if (std::getenv("WEB_LOAD_TRACE") && i % 10 == 9) {
      const auto s = process_stats();
      const struct mallinfo2 m = mallinfo2();
      std::ifstream maps("/proc/self/maps");
      int mappings = 0;
      for (std::string line; std::getline(maps, line);) ++mappings;
      std::fprintf(stderr,
                   "room cycle %d: threads %d, RSS %ld kB, heap %ld kB (malloc holds %zu kB: arena "
                   "%zu + mmap %zu), "
                   "mappings %d, fds %d\n",
                   i + 1, s.threads, s.rss_kb, s.heap_kb, (m.arena + m.hblkhd) / 1024,
                   m.arena / 1024, m.hblkhd / 1024, mappings, s.fds);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  out.after = process_stats();
  malloc_trim(0);
  out.rss_trimmed_kb = process_stats().rss_kb;
  out.extra = "rooms open after: " + std::to_string(h.server->rooms().size());
  return out;
}

CycleResult viewer_cycles(Harness& h, const Args& args, int cycles) {
  CycleResult out;
  const auto one = [&] {
    TabOptions o;
    o.width = args.width;
    o.height = args.height;
    o.events = false;
    const auto t0 = Clock::now();
    Tab tab(h.port(), o);
    bool ok = tab.open();
    const auto until = Clock::now() + std::chrono::seconds(5);
    while (ok && tab.frames() == 0 && Clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ok = ok && tab.frames() > 0;
    const auto t1 = Clock::now();
    tab.close();
    // the server notices a gone viewer when it next writes to it
    for (int i = 0; i < 200 && h.server->active_pictures() > 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    out.first_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    out.second_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t1).count());
    return ok;
  };
  for (int i = 0; i < 10; ++i) one();
  // the frames kept for picking (kKeptFrames, each holding the state it
  // showed) fill up first: a tab watches until that many have gone out
  const long heap0 = process_stats().heap_kb;
  {
    TabOptions o;
    o.width = args.width;
    o.height = args.height;
    o.events = false;
    Tab tab(h.port(), o);
    tab.open();
    const auto until = Clock::now() + std::chrono::seconds(60);
    while (tab.frames() < static_cast<long>(kKeptFrames) + 30 && Clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (int i = 0; i < 200 && h.server->active_pictures() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  out.first_ms.clear();
  out.second_ms.clear();
  out.before = process_stats();
  const long kept_frames_kb = out.before.heap_kb - heap0;
  for (int i = 0; i < cycles; ++i) {
    out.failed += one() ? 0 : 1;
    if (i + 1 == cycles / 2) out.half = process_stats();
    if (std::getenv("WEB_LOAD_TRACE") && i % 20 == 19) {
      const auto s = process_stats();
      std::fprintf(stderr, "viewer cycle %d: threads %d, RSS %ld kB, heap %ld kB, fds %d\n", i + 1,
                   s.threads, s.rss_kb, s.heap_kb, s.fds);
    }
  }
  out.after = process_stats();
  malloc_trim(0);
  out.rss_trimmed_kb = process_stats().rss_kb;
  out.extra = "heap of the " + std::to_string(kKeptFrames) +
              " kept frames: " + fmt("%+.0f kB", static_cast<double>(kept_frames_kb)) +
              "; streams open after: " + std::to_string(h.server->active_streams()) +
              ", viewers kept: " + std::to_string(h.runtime->viewers().size()) +
              " (forgotten 120 s after their stream)";
  return out;
}

void print_cycles(const Args& args, const CycleResult& rooms, const CycleResult& viewers) {
  const auto stat = [](const ProcessStats& a, const ProcessStats& b) {
    return std::array<std::string, 3>{
        std::to_string(a.threads) + " -> " + std::to_string(b.threads),
        std::to_string(a.rss_kb) + " -> " + std::to_string(b.rss_kb) + " kB (" +
            fmt("%+.0f", static_cast<double>(b.rss_kb - a.rss_kb)) + ")",
        std::to_string(a.fds) + " -> " + std::to_string(b.fds)};
  };
  const auto r = stat(rooms.before, rooms.after), v = stat(viewers.before, viewers.after);
  const auto heap = [](const ProcessStats& a, const ProcessStats& b) {
    return std::to_string(a.heap_kb) + " -> " + std::to_string(b.heap_kb) + " kB (" +
           fmt("%+.0f", static_cast<double>(b.heap_kb - a.heap_kb)) + ")";
  };
  const auto times = [](const std::vector<double>& x) {
    return fmt("%.0f / %.0f", percentile(x, 0.5), percentile(x, 0.99)) +
           fmt(" / %.0f ms", percentile(x, 1.0));
  };
  Table t{
      {"", std::to_string(args.room_cycles) + " room create/close",
       std::to_string(args.cycles) + " viewer connect/disconnect", "target"},
      {"threads", r[0], v[0], std::string("+").append(std::to_string(kThreadMargin))},
      {"RSS", r[1], v[1],
       std::string("<= +").append(std::to_string(kRssMarginKb / 1024)).append(" MB")},
      {"  RSS over the second half of the cycles", fmt("%+.0f kB", static_cast<double>(rooms.after.rss_kb - rooms.half.rss_kb)),
       fmt("%+.0f kB", static_cast<double>(viewers.after.rss_kb - viewers.half.rss_kb)), ""},
      {"  RSS after, once malloc_trim(0) gave free memory back",
       std::to_string(rooms.rss_trimmed_kb) + " kB", std::to_string(viewers.rss_trimmed_kb) + " kB",
       ""},
      {"  malloc's bytes in use (mallinfo2)", heap(rooms.before, rooms.after),
       heap(viewers.before, viewers.after), ""},
      {"open file descriptors", r[2], v[2], std::string("<= +").append(std::to_string(kFdMargin))},
      {"failed cycles", std::to_string(rooms.failed), std::to_string(viewers.failed), "0"},
      {"p50 / p99 / max", "POST " + times(rooms.first_ms) + "; DELETE " + times(rooms.second_ms),
       "to the first frame " + times(viewers.first_ms) + "; closed " + times(viewers.second_ms),
       ""},
      {"streams ended with their room",
       std::to_string(rooms.streams_ended) + " of " + std::to_string(rooms.streams_checked), "-",
       "all"},
      {"after", rooms.extra, viewers.extra, ""},
      {"no growth: threads, descriptors, RSS", growth(rooms), growth(viewers), ""}};
  print_table(t);
}

}  // namespace

void run_half_open(const Args& args, const std::string& sessions) {
  const ServerOptions defaults;
  Harness h(args, sessions);
  const FloodResult burst = flood(h, args.half_open, 50, std::chrono::milliseconds(50), 0);
  const FloodResult sustained = flood(h, args.half_open, static_cast<int>(args.flood * 10),
                                      std::chrono::milliseconds(100), args.flood);
  print_flood(args, burst, sustained, defaults.connections.per_address,
              defaults.connections.request_deadline_ms);
}

void run_cycles(const Args& args, const std::string& sessions) {
  Harness h(args, sessions);
  const CycleResult rooms = room_cycles(h, args.room_cycles);
  const CycleResult viewers = viewer_cycles(h, args, args.cycles);
  print_cycles(args, rooms, viewers);
}

}  // namespace jenga::bench
