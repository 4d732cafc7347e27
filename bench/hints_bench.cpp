// The hints under load (issue 20), side by side in one run: the server as
// `jenga serve` makes it (one-player, 18 levels, the stream's defaults, the
// hints' worker at its defaults: 2 threads at SCHED_IDLE) with one browser
// tab (a viewer, its picture at the page's size, its event stream). Twice,
// each on a fresh server with the same seed: hints off (the anchor), then on.
// Each run plays one turn (the honest autoplay's choice, by REST), then
// measures from the turn's end: how long until every legal block's hint is
// in, and meanwhile the simulation's real-time factor, the picture's frame
// rate and GET api/state's latency. Also the first hints of the game, at the
// start (the tower at rest, no turn yet).
// On demand: build/bench/hints_bench [--seed S] [--window S] [--levels N]
#include "bench/machine.h"
#include "bench/web_load_clients.h"
#include "bench/web_load_server.h"

#include <cstring>
#include <filesystem>

namespace jenga::bench {
namespace {

using nlohmann::json;

struct HintArgs {
  uint64_t seed = 1;
  int levels = 18;
  double window = 30;  // s measured after the turn's end (at least until the hints are in)
};

struct RunResult {
  double first_ready = -1;  // s from the server's start until the game's first hints were all in
  double ready = -1;        // s from the turn's end until all its hints were in (-1: not within the window)
  int hints = 0;
  double rtf = 0;           // simulated s per wall s over the window
  double fps = 0;           // the tab's frames a second over the window
  double worst_gap = 0;     // s, the longest wait between two frames
  std::vector<double> rest_ms;
  std::string block;
};

json get(int port, const std::string& path, double* ms = nullptr) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(20, 0);
  const auto t0 = Clock::now();
  auto r = c.Get(path.c_str());
  if (ms) *ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (!r || r->status != 200) throw std::runtime_error("GET " + path + " failed");
  return json::parse(r->body);
}

int post(int port, const std::string& path, const json& body) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(20, 0);
  auto r = c.Post(path.c_str(), body.dump(), "application/json");
  return r ? r->status : 0;
}

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

RunResult run(const HintArgs& a, bool hints, const std::string& sessions) {
  Args args;
  args.levels = a.levels;
  args.seed = a.seed;
  // the product's default game: Harness makes autoplay, so the room gets a one-player game
  Harness h(args, sessions);
  const auto started = Clock::now();
  if (post(h.port(), "/api/game", {{"mode", "one-player"}, {"levels", a.levels}, {"seed", a.seed}}) != 202)
    throw std::runtime_error("new game refused");
  TabOptions to;
  Tab tab(h.port(), to);
  if (!tab.open()) throw std::runtime_error("the tab could not open its streams");
  RunResult out;
  if (hints) {
    if (post(h.port(), "/api/hints", {{"on", true}}) != 200) throw std::runtime_error("hints refused");
    while (since(started) < 300) {
      const json s = get(h.port(), "/api/hints");
      if (s["status"] == "ready") {
        out.first_ready = since(started);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  } else {
    std::this_thread::sleep_for(std::chrono::seconds(3));
  }
  // one turn: the block the honest autoplay ranks first (the middle of a mid level)
  const json st = get(h.port(), "/api/state");
  uint32_t block = 0;
  int best = 1 << 30;
  for (const json& b : st["tower"]) {
    if (!b["legal"].get<bool>()) continue;
    const int level = b["level"], slot = b["slot"];
    const int score = std::abs(level - a.levels / 2) * 3 + (slot == 1 ? 0 : 1);
    if (score < best) best = score, block = b["id"];
  }
  out.block = std::to_string(block);
  if (post(h.port(), "/api/select", {{"block", block}}) != 202) throw std::runtime_error("select refused");
  const size_t turns = st["turns"];
  while (true) {
    const json s = get(h.port(), "/api/state");
    if (s["turn"].is_null() && s["turns"].get<size_t>() > turns) break;
    if (since(started) > 400) throw std::runtime_error("the turn did not end");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // the window, from the turn's end
  const auto t0 = Clock::now();
  const double sim0 = get(h.port(), "/api/state")["sim_time"];
  const long frames0 = tab.frames();
  tab.reset_gap();
  while (since(t0) < a.window || (hints && out.ready < 0 && since(t0) < 120)) {
    double ms = 0;
    get(h.port(), "/api/state", &ms);
    out.rest_ms.push_back(ms);
    if (hints && out.ready < 0) {
      const json s = get(h.port(), "/api/hints");
      if (s["status"] == "ready") {
        out.ready = since(t0);
        out.hints = s["total"];
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const double wall = since(t0);
  const double sim1 = get(h.port(), "/api/state")["sim_time"];
  out.rtf = (sim1 - sim0) / wall;
  out.fps = static_cast<double>(tab.frames() - frames0) / wall;
  out.worst_gap = tab.max_gap();
  tab.close();
  return out;
}

bool parse(int argc, char** argv, HintArgs& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (i + 1 >= argc) return false;
    const char* v = argv[++i];
    if (k == "--seed") a.seed = std::strtoull(v, nullptr, 10);
    else if (k == "--levels") a.levels = std::atoi(v);
    else if (k == "--window") a.window = std::atof(v);
    else return false;
  }
  return a.levels >= 4 && a.window > 0;
}

}  // namespace
}  // namespace jenga::bench

int main(int argc, char** argv) {
  using namespace jenga::bench;
  HintArgs a;
  if (!parse(argc, argv, a)) {
    std::fprintf(stderr, "usage: hints_bench [--seed S] [--levels N] [--window S]\n");
    return 2;
  }
  const std::string sessions =
      (std::filesystem::temp_directory_path() / ("jenga_hints_bench_" + std::to_string(::getpid()))).string();
  std::printf("hints_bench on %s; load average %s at the start\n", machine_description().c_str(),
              load_average().c_str());
  std::printf("one-player, %d levels, seed %llu; one tab (viewer, picture at 940x760, events); "
              "window %.0f s from the turn's end\n",
              a.levels, static_cast<unsigned long long>(a.seed), a.window);
  try {
    const RunResult off = run(a, false, sessions);
    const RunResult on = run(a, true, sessions);
    Table t = {{"", "hints off (anchor)", "hints on"},
               {"block played", off.block, on.block},
               {"first hints of the game ready (s from start)", "-", fmt("%.1f", on.first_ready)},
               {"hints after the turn", "-", std::to_string(on.hints)},
               {"all ready (s from the turn's end; target <= 15)", "-", on.ready < 0 ? "not ready" : fmt("%.1f", on.ready)},
               {"sim real-time factor (target >= 0.98)", fmt("%.3f", off.rtf), fmt("%.3f", on.rtf)},
               {"picture fps (target >= 25)", fmt("%.1f", off.fps), fmt("%.1f", on.fps)},
               {"longest frame gap (s)", fmt("%.2f", off.worst_gap), fmt("%.2f", on.worst_gap)},
               {"GET api/state p50 / p99 (ms)", fmt("%.1f / ", percentile(off.rest_ms, 0.5)) + fmt("%.1f", percentile(off.rest_ms, 0.99)),
                fmt("%.1f / ", percentile(on.rest_ms, 0.5)) + fmt("%.1f", percentile(on.rest_ms, 0.99))}};
    print_table(t);
    std::printf("load average %s at the end\n", load_average().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hints_bench: %s\n", e.what());
    return 1;
  }
  std::error_code ec;
  std::filesystem::remove_all(sessions, ec);
  return 0;
}
