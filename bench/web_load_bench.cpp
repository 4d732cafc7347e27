// The web server under load on loopback (issues 7 and 18), in one process
// with the product's defaults (ServerOptions{}, RuntimeOptions{} but for the
// game, the sessions folder and port 0). Printed side by side, each figure
// beside its target:
//  1. rooms under load: `rooms` autoplay rooms (the default one and the
//     others made by POST /api/rooms, each its own seed), each with 4 tabs
//     (a viewer, its MJPEG picture and its event stream), 2 of them with a
//     camera of their own that a user drags now and then, and GET api/state
//     at a steady rate in every room; beside it the same with one room (the
//     anchor). Per room: the real-time factor (>= 0.98), shared-view fps
//     (>= 25), own-camera fps (>= 15), REST p99 (<= 50 ms);
//  2. one room, 16 tabs on the default settings (all connected, every
//     picture >= 20 fps), beside the same game with no viewers (issue 7's
//     runs, REST state and pick);
//  3. half-open connections from one address (127.0.0.2) that send a request
//     line and a header and stall: other clients' latency meanwhile (every
//     answer within 1 s), how many were refused, how long the rest were held;
//  4. room create/close and viewer connect/disconnect cycles: threads, RSS
//     and file descriptors before and after (no growth past a small margin).
// Usage: web_load_bench [--duration S] [--warmup S] [--rooms N] [--rest-rate R]
//   [--tabs N] [--size WxH] [--half-open N] [--flood S] [--room-cycles C] [--cycles C]
//   [--levels L] [--only 1234]
// clang-format off
#include "bench/web_load_server.h"  // the project's headers (Eigen) before the system's and httplib's
#include "bench/machine.h"
#include "bench/web_load_clients.h"
#include "bench/web_load_limits.h"

#include <sys/resource.h>
#include <unistd.h>
// clang-format on

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace jenga;
using namespace jenga::web;
using namespace jenga::bench;
using nlohmann::json;

// targets (issue 18)
constexpr double kRtfTarget = 0.98;
constexpr double kSharedFpsTarget = 25, kOwnFpsTarget = 15, kTabFpsTarget = 20;
constexpr double kRestP99TargetMs = 50;
// a real-time factor sample this low is a stall of the simulation (counted apart)
constexpr double kRtfLow = 0.9;

// ---- load runs (1 and 2) ----

struct RoomPlan {
  uint64_t seed = 1;
  int tabs = 0, own = 0;  // tabs, and how many of them have their own camera
  bool events = true;
  std::vector<std::string> rest;  // paths in the room (after its base), GET in turn
  double rest_rate = 10;
};

struct RoomResult {
  std::string id;
  uint64_t seed = 0;
  double create_s = 0;                             // POST /api/rooms
  double rtf_mean = 0, rtf_min = 0, sim_rate = 0;  // sampled factor; sim time / wall
  int rtf_samples = 0, rtf_low = 0;                // samples, and those below kRtfLow
  std::vector<double> shared_fps, own_fps;
  double max_gap_s = 0;
  int not_opened = 0, refused_pictures = 0, refused_events = 0;
  long bad_frames = 0;
  double events_per_s = 0;
  std::vector<double> rest_ms;
  int rest_errors = 0;
  double renders_per_s = 0, draws_per_s = 0, redrawn = 0;
  int frame_w = 0, frame_h = 0;
  int turns = 0;
};

struct LoadResult {
  std::vector<RoomResult> rooms;
  std::vector<double> camera_ms;
  long camera_moves = 0;
  int camera_errors = 0;
  double wall_s = 0;
  std::string load;
  CpuTimes cpu;  // over the measured window
};

LoadResult load_run(const Args& args, const std::vector<RoomPlan>& plans,
                    const std::string& sessions) {
  Harness h(args, sessions);
  LoadResult out;
  std::vector<std::shared_ptr<GameRuntime>> rts;
  for (size_t r = 0; r < plans.size(); ++r) {
    RoomResult rr;
    rr.seed = plans[r].seed;
    if (r == 0) {
      rr.id = kDefaultRoom;
    } else {
      const auto t0 = Clock::now();
      rr.id =
          h.create_room({{"mode", "autoplay"}, {"levels", args.levels}, {"seed", plans[r].seed}});
      rr.create_s = std::chrono::duration<double>(Clock::now() - t0).count();
      if (rr.id.empty()) throw std::runtime_error("POST /api/rooms refused");
    }
    rts.push_back(h.server->rooms().find(rr.id));
    out.rooms.push_back(rr);
  }
  // the default room through its own routes (as a browser at / does), the others under /rooms/{id}/
  const auto room_of = [&](size_t r) { return r == 0 ? std::string() : out.rooms[r].id; };

  std::vector<std::vector<std::unique_ptr<Tab>>> tabs(plans.size());
  std::vector<DraggedCamera> cams;
  for (size_t r = 0; r < plans.size(); ++r)
    for (int i = 0; i < plans[r].tabs; ++i) {
      TabOptions o;
      o.room = room_of(r);
      o.width = args.width;
      o.height = args.height;
      o.events = plans[r].events;
      auto tab = std::make_unique<Tab>(h.port(), o);
      if (!tab->open()) ++out.rooms[r].not_opened;
      // own cameras start either side of the room's view
      if (i < plans[r].own && !tab->viewer().empty())
        cams.push_back({o.room, tab->viewer(), rts[r]->view().azimuth + (i % 2 ? -0.7 : 0.7)});
      tabs[r].push_back(std::move(tab));
    }
  CameraDrags drags(h.port(), cams, 8.0, 1.0);
  if (!cams.empty() && !drags.start())
    std::fprintf(stderr, "web_load_bench: a first camera move failed\n");
  std::vector<std::unique_ptr<RestLoad>> rest;
  for (size_t r = 0; r < plans.size(); ++r) {
    std::vector<std::string> paths;
    for (const auto& p : plans[r].rest) paths.push_back(room_base(room_of(r)) + p);
    if (paths.empty()) continue;
    rest.push_back(
        std::make_unique<RestLoad>(h.port(), paths, plans[r].rest_rate,
                                   static_cast<double>(r) / static_cast<double>(plans.size())));
    rest.back()->start();
  }

  std::this_thread::sleep_for(std::chrono::duration<double>(args.warmup));
  out.load = load_average();
  std::vector<std::vector<long>> frames0(plans.size());
  std::vector<long> events0(plans.size(), 0);
  std::vector<uint64_t> renders0, draws0, redrawn0;
  std::vector<double> sim0;
  for (size_t r = 0; r < plans.size(); ++r) {
    for (auto& t : tabs[r]) {
      frames0[r].push_back(t->frames());
      events0[r] += t->events();
      t->reset_gap();
    }
    renders0.push_back(rts[r]->renders());
    redrawn0.push_back(rts[r]->redrawn_ppm());
    draws0.push_back(rts[r]->draws());
    sim0.push_back(rts[r]->published()->snapshot.time);
  }
  const CpuTimes cpu0 = cpu_times();
  const auto wall0 = Clock::now();
  // the real-time factor as the runtime reports it (over its last second), sampled
  std::vector<std::vector<double>> rtf(plans.size());
  while (Clock::now() - wall0 < std::chrono::duration<double>(args.duration)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    for (size_t r = 0; r < plans.size(); ++r) rtf[r].push_back(rts[r]->real_time_factor());
  }
  const auto wall1 = Clock::now();
  const CpuTimes cpu1 = cpu_times();
  const double wall = std::chrono::duration<double>(wall1 - wall0).count();
  out.cpu = {cpu1.rasterizer - cpu0.rasterizer, cpu1.niced - cpu0.niced, cpu1.other - cpu0.other,
             cpu1.machine_busy - cpu0.machine_busy, cpu1.machine_total - cpu0.machine_total};
  out.wall_s = wall;
  for (size_t r = 0; r < plans.size(); ++r) {
    RoomResult& rr = out.rooms[r];
    rr.rtf_mean = mean(rtf[r]);
    rr.rtf_min = rtf[r].empty() ? 0 : *std::min_element(rtf[r].begin(), rtf[r].end());
    rr.rtf_samples = static_cast<int>(rtf[r].size());
    rr.rtf_low = static_cast<int>(
        std::count_if(rtf[r].begin(), rtf[r].end(), [](double x) { return x < kRtfLow; }));
    if (std::getenv("WEB_LOAD_TRACE")) {
      std::fprintf(stderr, "rtf %s:", rr.id.c_str());
      for (double x : rtf[r]) std::fprintf(stderr, " %.2f", x);
      std::fprintf(stderr, "\n");
    }
    const auto p = rts[r]->published();
    rr.sim_rate = (p->snapshot.time - sim0[r]) / wall;
    rr.turns = static_cast<int>(p->game.turns());
    rr.renders_per_s = static_cast<double>(rts[r]->renders() - renders0[r]) / wall;
    rr.draws_per_s = static_cast<double>(rts[r]->draws() - draws0[r]) / wall;
    if (rts[r]->renders() > renders0[r])
      rr.redrawn = 1e-6 * static_cast<double>(rts[r]->redrawn_ppm() - redrawn0[r]) /
                   static_cast<double>(rts[r]->renders() - renders0[r]);
    long events = 0;
    for (size_t i = 0; i < tabs[r].size(); ++i) {
      const Tab& t = *tabs[r][i];
      const double fps = static_cast<double>(t.frames() - frames0[r][i]) / wall;
      (static_cast<int>(i) < plans[r].own ? rr.own_fps : rr.shared_fps).push_back(fps);
      rr.max_gap_s = std::max(rr.max_gap_s, t.max_gap());
      rr.refused_pictures += t.picture_status() == 503 ? 1 : 0;
      rr.refused_events += t.events_status() == 503 ? 1 : 0;
      rr.bad_frames += t.bad_frames();
      events += t.events();
      if (rr.frame_w == 0) {
        rr.frame_w = t.frame_width();
        rr.frame_h = t.frame_height();
      }
    }
    rr.events_per_s = tabs[r].empty() ? 0
                                      : static_cast<double>(events - events0[r]) / wall /
                                            static_cast<double>(tabs[r].size());
  }
  size_t k = 0;
  for (size_t r = 0; r < plans.size(); ++r) {
    if (plans[r].rest.empty()) continue;
    out.rooms[r].rest_ms = rest[k]->latencies(wall0, wall1);
    out.rooms[r].rest_errors = rest[k]->errors(wall0, wall1);
    ++k;
  }
  drags.stop();
  out.camera_ms = drags.latencies();
  out.camera_moves = drags.moves();
  out.camera_errors = drags.errors();
  for (auto& r : rest) r->stop();
  for (auto& room : tabs)
    for (auto& t : room) t->close();
  return out;
}

// where the CPU went: the process's threads in cores, and how busy the machine was
std::string cpu_line(const LoadResult& l) {
  const double w = l.wall_s > 0 ? l.wall_s : 1;
  return fmt("rasterizer (llvmpipe) %.2f, render threads (nice 10) %.2f", l.cpu.rasterizer / w,
             l.cpu.niced / w) +
         fmt(", the rest %.2f cores; machine %.0f %% busy", l.cpu.other / w,
             l.cpu.machine_total > 0 ? 100 * l.cpu.machine_busy / l.cpu.machine_total : 0);
}

std::string min_mean(const std::vector<double>& v) {
  if (v.empty()) return "-";
  return fmt("%.1f / ", *std::min_element(v.begin(), v.end())) + fmt("%.1f", mean(v));
}
double min_of(const std::vector<double>& v) {
  return v.empty() ? 0 : *std::min_element(v.begin(), v.end());
}

void print_rooms(const Args& args, const LoadResult& anchor, const LoadResult& rooms) {
  std::vector<std::pair<std::string, const RoomResult*>> cols;
  for (const auto& r : anchor.rooms) cols.push_back({"1 room (anchor)", &r});
  for (size_t i = 0; i < rooms.rooms.size(); ++i)
    cols.push_back(
        {std::to_string(rooms.rooms.size()) + " rooms: " + rooms.rooms[i].id, &rooms.rooms[i]});
  const auto row = [&](const std::string& name, auto cell, const std::string& target) {
    std::vector<std::string> out{name};
    for (const auto& c : cols) out.push_back(cell(*c.second));
    out.push_back(target);
    return out;
  };
  Table t;
  t.push_back(row(
      "", [&](const RoomResult&) { return std::string(); }, "target"));
  for (size_t i = 0; i < cols.size(); ++i) t[0][i + 1] = cols[i].first;
  t.push_back(row(
      "seed", [](const RoomResult& r) { return std::to_string(r.seed); }, ""));
  t.push_back(row(
      "real-time factor, mean (min)",
      [](const RoomResult& r) { return fmt("%.3f (%.2f)", r.rtf_mean, r.rtf_min); }, ">= 0.98"));
  t.push_back(row(
      "samples below 0.9 (of)",
      [](const RoomResult& r) {
        return std::to_string(r.rtf_low) + " (" + std::to_string(r.rtf_samples) + ")";
      },
      ""));
  t.push_back(row(
      "simulated s / wall s", [](const RoomResult& r) { return fmt("%.3f", r.sim_rate); }, ""));
  t.push_back(row(
      "shared-view fps, min / mean", [](const RoomResult& r) { return min_mean(r.shared_fps); },
      ">= 25"));
  t.push_back(row(
      "own-camera fps, min / mean", [](const RoomResult& r) { return min_mean(r.own_fps); },
      ">= 15"));
  t.push_back(row(
      "longest wait for a frame", [](const RoomResult& r) { return fmt("%.2f s", r.max_gap_s); },
      ""));
  t.push_back(row(
      "REST p50 / p99 (max), ms",
      [](const RoomResult& r) {
        return fmt("%.1f / %.1f", percentile(r.rest_ms, 0.5), percentile(r.rest_ms, 0.99)) +
               fmt(" (%.0f)", percentile(r.rest_ms, 1.0));
      },
      "p99 <= 50"));
  t.push_back(row(
      "REST answers (errors)",
      [](const RoomResult& r) {
        return std::to_string(r.rest_ms.size()) + " (" + std::to_string(r.rest_errors) + ")";
      },
      ""));
  t.push_back(row(
      "renders / draws a second",
      [](const RoomResult& r) { return fmt("%.1f / %.1f", r.renders_per_s, r.draws_per_s); }, ""));
  t.push_back(row(
      "pixels drawn a render", [](const RoomResult& r) { return fmt("%.0f %%", 100.0 * r.redrawn); }, ""));
  t.push_back(row(
      "picture served",
      [](const RoomResult& r) {
        return std::to_string(r.frame_w) + "x" + std::to_string(r.frame_h);
      },
      ""));
  t.push_back(row(
      "events a tab a second", [](const RoomResult& r) { return fmt("%.1f", r.events_per_s); },
      ""));
  t.push_back(row(
      "tabs refused (pictures, events)",
      [](const RoomResult& r) {
        return std::to_string(r.not_opened) + " (" + std::to_string(r.refused_pictures) + ", " +
               std::to_string(r.refused_events) + ")";
      },
      "0"));
  t.push_back(row(
      "broken frames", [](const RoomResult& r) { return std::to_string(r.bad_frames); }, "0"));
  t.push_back(row(
      "POST /api/rooms",
      [](const RoomResult& r) {
        return r.create_s > 0 ? fmt("%.2f s", r.create_s) : std::string("-");
      },
      ""));
  t.push_back(row(
      "targets met",
      [](const RoomResult& r) {
        const bool ok = r.rtf_mean >= kRtfTarget && min_of(r.shared_fps) >= kSharedFpsTarget &&
                        min_of(r.own_fps) >= kOwnFpsTarget &&
                        percentile(r.rest_ms, 0.99) <= kRestP99TargetMs && r.rest_errors == 0 &&
                        r.bad_frames == 0 &&
                        r.not_opened + r.refused_pictures + r.refused_events == 0;
        return std::string(yes(ok));
      },
      ""));
  print_table(t);
  const auto cams = [](const LoadResult& l) {
    return std::to_string(l.camera_moves) + " moves, p50 " +
           fmt("%.1f", percentile(l.camera_ms, 0.5)) + " ms, p99 " +
           fmt("%.1f", percentile(l.camera_ms, 0.99)) + " ms, " + std::to_string(l.camera_errors) +
           " errors";
  };
  std::printf("  POST api/camera (drags): anchor %s; %zu rooms %s\n", cams(anchor).c_str(),
              rooms.rooms.size(), cams(rooms).c_str());
  std::printf("  load average after warm-up: anchor %s; %zu rooms %s\n", anchor.load.c_str(),
              rooms.rooms.size(), rooms.load.c_str());
  std::printf("  CPU, anchor: %s\n  CPU, %zu rooms: %s\n", cpu_line(anchor).c_str(),
              rooms.rooms.size(), cpu_line(rooms).c_str());
  (void)args;
}

void print_tabs(const Args& args, const LoadResult& none, const LoadResult& tabs) {
  const RoomResult& a = none.rooms[0];
  const RoomResult& b = tabs.rooms[0];
  const double change = a.rtf_mean > 0 ? (b.rtf_mean - a.rtf_mean) / a.rtf_mean : 0;
  const int refused = b.not_opened + b.refused_pictures + b.refused_events;
  Table t{
      {"", "A: no viewers (anchor)", "B: " + std::to_string(args.tabs) + " tabs", "target"},
      {"real-time factor, mean (min)", fmt("%.3f (%.2f)", a.rtf_mean, a.rtf_min),
       fmt("%.3f (%.2f)", b.rtf_mean, b.rtf_min),
       "B within 5 % of A: " + fmt("%+.1f %% ", 100 * change) + yes(std::abs(change) <= 0.05)},
      {"samples below 0.9 (of)",
       std::to_string(a.rtf_low) + " (" + std::to_string(a.rtf_samples) + ")",
       std::to_string(b.rtf_low) + " (" + std::to_string(b.rtf_samples) + ")", ""},
      {"simulated s / wall s", fmt("%.3f", a.sim_rate), fmt("%.3f", b.sim_rate), ""},
      {"tabs connected (pictures 503, events 503)", "-",
       std::to_string(args.tabs - b.not_opened - std::max(b.refused_pictures, b.refused_events)) +
           " of " + std::to_string(args.tabs) + " (" + std::to_string(b.refused_pictures) + ", " +
           std::to_string(b.refused_events) + ")",
       std::string("all: ") + yes(refused == 0)},
      {"picture fps, min / mean", "-", min_mean(b.shared_fps),
       std::string("every one >= 20: ") +
           yes(!b.shared_fps.empty() && min_of(b.shared_fps) >= kTabFpsTarget)},
      {"longest wait for a frame", "-", fmt("%.2f s", b.max_gap_s), ""},
      {"renders / draws a second", "-", fmt("%.1f / %.1f", b.renders_per_s, b.draws_per_s), ""},
      {"picture served", "-", std::to_string(b.frame_w) + "x" + std::to_string(b.frame_h), ""},
      {"broken frames", "-", std::to_string(b.bad_frames), "0"},
      {"REST p50 / p99 (max), ms",
       fmt("%.2f / %.1f", percentile(a.rest_ms, 0.5), percentile(a.rest_ms, 0.99)) +
           fmt(" (%.0f)", percentile(a.rest_ms, 1)),
       fmt("%.2f / %.1f", percentile(b.rest_ms, 0.5), percentile(b.rest_ms, 0.99)) +
           fmt(" (%.0f)", percentile(b.rest_ms, 1)),
       std::string("p99 <= 50: ") + yes(std::max(percentile(a.rest_ms, 0.99),
                                                 percentile(b.rest_ms, 0.99)) <= kRestP99TargetMs)},
      {"REST answers (errors)",
       std::to_string(a.rest_ms.size()) + " (" + std::to_string(a.rest_errors) + ")",
       std::to_string(b.rest_ms.size()) + " (" + std::to_string(b.rest_errors) + ")", ""},
      {"load average after warm-up", none.load, tabs.load, ""}};
  print_table(t);
  std::printf("  CPU, A: %s\n  CPU, B: %s\n", cpu_line(none).c_str(), cpu_line(tabs).c_str());
}

bool parse_args(int argc, char** argv, Args& args) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return false;
    const char* v = argv[++i];
    if (a == "--duration")
      args.duration = std::atof(v);
    else if (a == "--warmup")
      args.warmup = std::atof(v);
    else if (a == "--rooms")
      args.rooms = std::atoi(v);
    else if (a == "--rest-rate")
      args.rest_rate = std::atof(v);
    else if (a == "--tabs")
      args.tabs = std::atoi(v);
    else if (a == "--size") {
      if (std::sscanf(v, "%dx%d", &args.width, &args.height) != 2) return false;
    } else if (a == "--half-open")
      args.half_open = std::atoi(v);
    else if (a == "--flood")
      args.flood = std::atof(v);
    else if (a == "--room-cycles")
      args.room_cycles = std::atoi(v);
    else if (a == "--cycles")
      args.cycles = std::atoi(v);
    else if (a == "--levels")
      args.levels = std::atoi(v);
    else if (a == "--only")
      args.only = v;
    else
      return false;
  }
  return args.duration > 0 && args.warmup >= 0 && args.rooms >= 1 && args.rest_rate > 0 &&
         args.tabs >= 0 && args.width > 0 && args.height > 0 && args.half_open >= 0 &&
         args.flood >= 0 && args.room_cycles >= 0 && args.cycles >= 0 && args.levels >= 3;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse_args(argc, argv, args)) {
    std::fprintf(
        stderr,
        "usage: web_load_bench [--duration S] [--warmup S] [--rooms N] [--rest-rate R] [--tabs N]\n"
        "  [--size WxH] [--half-open N] [--flood S] [--room-cycles C] [--cycles C] [--levels L]\n"
        "  [--only 1234]\n");
    return 2;
  }
  // the half-open connections and their server ends need descriptors
  rlimit fds{};
  if (::getrlimit(RLIMIT_NOFILE, &fds) == 0 && fds.rlim_cur < fds.rlim_max) {
    fds.rlim_cur = fds.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &fds);
  }
  const std::string sessions =
      (std::filesystem::temp_directory_path() / ("jenga_web_load_" + std::to_string(::getpid())))
          .string();
  const auto has = [&](char part) { return args.only.find(part) != std::string::npos; };
  const auto start = Clock::now();
  const ServerOptions defaults;
  std::printf("web_load_bench on %s; load average %s at the start\n", machine_description().c_str(),
              load_average().c_str());
  std::printf(
      "server defaults: %d pictures (%d a room), %d event streams (%d a room), %d REST workers, %d "
      "connections an "
      "address, request deadline %.1f s\n",
      defaults.max_pictures, defaults.max_room_pictures, defaults.max_events,
      defaults.max_room_events, defaults.rest_threads, defaults.connections.per_address,
      defaults.connections.request_deadline_ms / 1000.0);
  std::printf(
      "autoplay, %d levels; load runs %.0f s measured after %.0f s of warm-up; pictures asked at "
      "%dx%d\n"
      "(the page's ask in a 1280x760 window unless --size says otherwise)\n",
      args.levels, args.duration, args.warmup, args.width, args.height);

  try {
    if (has('1')) {
      std::printf(
          "\n1. Rooms under load: 4 tabs a room (viewer, picture, events), 2 with their own camera "
          "(dragged\n"
          "   1 s in 8, a move every 33 ms), GET api/state %.0f/s in each room\n",
          args.rest_rate);
      const auto plan = [&](uint64_t seed) {
        RoomPlan p;
        p.seed = seed;
        p.tabs = 4;
        p.own = 2;
        p.rest = {"api/state"};
        p.rest_rate = args.rest_rate;
        return p;
      };
      const LoadResult anchor = load_run(args, {plan(args.seed)}, sessions);
      std::vector<RoomPlan> plans;
      for (int r = 0; r < args.rooms; ++r)
        plans.push_back(plan(args.seed + static_cast<uint64_t>(r)));
      const LoadResult rooms = load_run(args, plans, sessions);
      print_rooms(args, anchor, rooms);
      std::fflush(stdout);
    }
    if (has('2')) {
      std::printf(
          "\n2. One room, %d tabs (viewer, picture, events; the shared view), REST 20/s (state and "
          "pick)\n",
          args.tabs);
      RoomPlan p;
      p.seed = args.seed;
      p.rest_rate = 20;
      for (int i = 0; i < 10; ++i) {
        p.rest.push_back("api/state");
        p.rest.push_back("api/pick?x=" + std::to_string(300 + (i * 37) % 360) +
                         "&y=" + std::to_string(100 + (i * 53) % 340));
      }
      const LoadResult none = load_run(args, {p}, sessions);
      p.tabs = args.tabs;
      const LoadResult tabs = load_run(args, {p}, sessions);
      print_tabs(args, none, tabs);
      std::fflush(stdout);
    }
    if (has('3')) {
      std::printf(
          "\n3. %d half-open connections from 127.0.0.2 (a request line and a header, then "
          "nothing);\n"
          "   meanwhile GET /api/state from 127.0.0.1, a new connection each\n",
          args.half_open);
      run_half_open(args, sessions);
      std::fflush(stdout);
    }
    if (has('4')) {
      std::printf(
          "\n4. Cycles, one after another: POST /api/rooms {} + DELETE (every 20th with a tab open "
          "in the\n"
          "   room); POST api/viewers + stream.mjpg until its first frame, then closed\n");
      run_cycles(args, sessions);
    }
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "web_load_bench: %s\n", e.what());
    std::error_code ec;
    std::filesystem::remove_all(sessions, ec);
    return 1;
  }
  std::printf("\nwhole run: %.0f s\n", std::chrono::duration<double>(Clock::now() - start).count());
  std::error_code ec;
  std::filesystem::remove_all(sessions, ec);
  return 0;
}
