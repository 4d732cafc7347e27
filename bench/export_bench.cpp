// Issue 8's benchmark: export a 30 s session at 1280x720, 30 fps (900 frames)
// and report the ratio to real time (target >= 2x), beside the anchor a user
// would otherwise reach for: the same frames, as raw RGB down a pipe, encoded
// by the ffmpeg program with libx264 (same preset and crf as ours).
//
//   export_bench [SECONDS]   (default 30; a shorter run for a quick look)
//
// Runs, in one process on the same session:
//   0. first, in the fresh process as a user's `jenga export` runs: export_session
//      (replay, render and encode each on a thread of its own), and the anchor,
//      replay + render piped into ffmpeg
//   1. replay only: the physics and hash checks, no pictures
//   2. replay + render: the renderer's share (stream settings)
//   3. encode only: 90 rendered frames cycled to the length, through our
//      Mp4Writer and through `ffmpeg -f rawvideo ... -i -` from a pipe
//   4. export_session with the encoder on the render thread
// CPU seconds count every thread (and ffmpeg's, as a child): with 2 cores
// the best wall time is about half of them.
// Wall times on a shared machine: the load average is printed beside them.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "bench/machine.h"
#include "engine/video/mp4_writer.h"
#include "engine/video/video_reader.h"
#include "robots/model_io.h"
#include "web/session_export.h"

namespace {

using namespace jenga;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kWidth = 1280, kHeight = 720, kFps = 30, kCrf = 23;
const char* kPreset = "veryfast";

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  rusage c{};
  getrusage(RUSAGE_CHILDREN, &c);
  auto s = [](const rusage& r) {
    return r.ru_utime.tv_sec + r.ru_stime.tv_sec + (r.ru_utime.tv_usec + r.ru_stime.tv_usec) * 1e-6;
  };
  return s(u) + s(c);
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

// a session of at least `seconds`: one player, the robots' own choice of
// block each turn (deterministic from the seed), idle steps between turns
std::string record_session(const std::string& path, double seconds) {
  game::GameOptions o;
  o.levels = 18;
  o.seed = 1;
  o.record_path = path;
  game::Game g(default_arm_model(), default_scene_def(), o);
  const uint64_t steps = static_cast<uint64_t>(seconds / g.world().dt()) + 1;
  while (g.world().step_count() < steps) {
    if (!g.busy() && !g.over())
      if (const auto b = g.autoplay_choice()) g.select(*b);
    g.step();
  }
  g.close_session();
  return path;
}

// replays the session and renders its export frames as the export does,
// handing each to `on_frame` with the renderer that drew it
void replay_and_render(const game::Session& session, const ArmModel& model, const SceneDef& scene,
                       const web::ExportOptions& o, const web::ExportPlan& plan,
                       const std::function<void(const FrameView&, const Renderer&)>& on_frame) {
  Renderer renderer(o.render);
  const Camera camera = orbit_camera(o.view, o.width, o.height);
  int64_t next = 0;
  game::replay_session(session, model, scene, [&](const game::Game& g) {
    while (next < plan.frames && plan.step_of(next) == g.world().step_count()) {
      on_frame(renderer.render_frame(build_scene(web::export_scene_input(g, scene, model, camera))), renderer);
      ++next;
    }
  });
}

struct Row {
  std::string name;
  double wall = 0, cpu = 0;
  int64_t frames = 0;
  double video_s = 0;
};

void print(const Row& r) {
  std::printf("%-46s %8.2f s wall %8.2f s cpu %6.1f fps %6.2fx real time\n", r.name.c_str(), r.wall,
              r.cpu, r.frames / r.wall, r.video_s / r.wall);
  std::fflush(stdout);
}

Row timed(const std::string& name, int64_t frames, const std::function<void()>& body) {
  Row r;
  r.name = name;
  r.frames = frames;
  r.video_s = static_cast<double>(frames) / kFps;
  const double cpu0 = cpu_seconds();
  const auto t0 = Clock::now();
  body();
  r.wall = seconds_since(t0);
  r.cpu = cpu_seconds() - cpu0;
  print(r);
  return r;
}

FILE* open_ffmpeg(const std::string& out) {
  const std::string cmd = "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " +
                          std::to_string(kWidth) + "x" + std::to_string(kHeight) + " -r " +
                          std::to_string(kFps) + " -i - -c:v libx264 -preset " + kPreset +
                          " -crf " + std::to_string(kCrf) + " -pix_fmt yuv420p " + out;
  FILE* p = popen(cmd.c_str(), "w");
  if (!p) throw std::runtime_error("cannot start ffmpeg");
  return p;
}

void close_ffmpeg(FILE* p) {
  if (pclose(p) != 0) throw std::runtime_error("ffmpeg failed");
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 30.0;
  const fs::path dir =
      fs::temp_directory_path() / ("jenga_export_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::printf("export_bench: %.0f s session, %dx%d at %d fps, x264 %s crf %d\n", seconds, kWidth,
              kHeight, kFps, kPreset, kCrf);
  std::printf("machine: %s\nload average before: %s\n\n", bench::machine_description().c_str(),
              load_average().c_str());

  // recorded in a child process: the exports below start in a process that
  // has run nothing else yet, as `jenga export` does (after playing the
  // session in-process the same export ran 15-20 % slower)
  const std::string session_path = (dir / "s.jsonl").string();
  std::fflush(stdout);
  const pid_t child = ::fork();
  if (child == 0) {
    record_session(session_path, seconds);
    std::_Exit(0);
  }
  int child_status = 0;
  if (child < 0 || ::waitpid(child, &child_status, 0) != child || !WIFEXITED(child_status) ||
      WEXITSTATUS(child_status) != 0) {
    std::fprintf(stderr, "export_bench: recording the session failed\n");
    return 1;
  }
  const game::Session session = game::read_session(session_path);
  const SceneDef scene = default_scene_def();
  const ArmModel& model = default_arm_model();
  web::ExportOptions o;
  o.width = kWidth;
  o.height = kHeight;
  o.fps = kFps;
  o.crf = kCrf;
  o.to_s = seconds;
  const web::ExportPlan plan = web::plan_export(session, scene, o);
  const int64_t n = plan.frames;

  // 0. end to end, as a user runs it (later in the process the heap holds
  // the frames kept below)
  const std::string out = (dir / "export.mp4").string();
  timed("jenga export (3 threads: replay, render, encode)", n,
        [&] { web::export_session(session, model, scene, out, o); });
  // and the anchor beside it, in the same state of the process
  timed("replay + render | ffmpeg pipe (anchor)", n, [&] {
    FILE* p = open_ffmpeg((dir / "pipe.mp4").string());
    replay_and_render(session, model, scene, o, plan, [&](const FrameView& f, const Renderer&) {
      const Image img = to_image(f);
      fwrite(img.rgb.data(), 1, img.rgb.size(), p);
    });
    close_ffmpeg(p);
  });
  const VideoInfo info = probe_video(out);

  // 1. the replay alone
  timed("replay only (physics, hashes)", n, [&] {
    const auto r = game::replay_session(session, model, scene);
    if (!r.ok) throw std::runtime_error(r.message);
  });

  // 2. replay + render, keeping 90 frames for the encode-only runs
  std::vector<std::vector<uint8_t>> kept;  // RGB top-down
  const int64_t keep_every = std::max<int64_t>(1, n / 90);
  int64_t reused = 0;  // frames whose scene was the one before: not drawn again
  RenderTimings sum;  // where the frames' render time went, summed
  double redrawn = 0.0;
  int64_t whole = 0;  // frames drawn whole (the view or the shadow map's frame changed)
  const Row render = timed("replay + render (no encode)", n, [&] {
    int64_t frame = 0;
    replay_and_render(session, model, scene, o, plan, [&](const FrameView& f, const Renderer& renderer) {
      if (frame++ % keep_every == 0 && kept.size() < 90) kept.push_back(to_image(f).rgb);
      const RenderTimings& t = renderer.last_timings();
      reused += t.reused ? 1 : 0;
      sum.submit_ms += t.submit_ms;
      sum.execute_ms += t.execute_ms;
      sum.post_aa_ms += t.post_aa_ms;
      redrawn += t.redrawn;
      whole += !t.reused && t.redrawn == 1.0 ? 1 : 0;
    });
  });
  std::printf("%-46s %8.1f ms a frame, %lld of %lld frames unchanged (reused)\n", "  replay + render, per frame",
              1e3 * render.wall / static_cast<double>(n), static_cast<long long>(reused),
              static_cast<long long>(n));
  const double nf = static_cast<double>(n);
  std::printf("%-46s %8.2f ms submit, %.2f ms raster + read-back, %.2f ms AA; %.0f %% of the pixels drawn again, "
              "%lld frames whole\n\n",
              "  render, per frame", sum.submit_ms / nf, sum.execute_ms / nf, sum.post_aa_ms / nf, 100.0 * redrawn / nf,
              static_cast<long long>(whole));

  // 3. encode only, the same frames cycled to the same count
  timed("encode only: Mp4Writer (libavcodec libx264)", n, [&] {
    VideoOptions vo;
    vo.width = kWidth;
    vo.height = kHeight;
    vo.fps = kFps;
    vo.crf = kCrf;
    vo.preset = kPreset;
    Mp4Writer w((dir / "enc.mp4").string(), vo);
    for (int64_t k = 0; k < n; ++k)
      w.write(kept[static_cast<size_t>(k) % kept.size()].data(), PixelLayout::kRgbTopDown);
    w.finish();
  });
  timed("encode only: ffmpeg from a pipe (anchor)", n, [&] {
    FILE* p = open_ffmpeg((dir / "enc_ffmpeg.mp4").string());
    for (int64_t k = 0; k < n; ++k)
      fwrite(kept[static_cast<size_t>(k) % kept.size()].data(), 1, kept[0].size(), p);
    close_ffmpeg(p);
  });
  std::printf("\n");

  web::ExportOptions one = o;
  one.threaded_encoder = false;
  timed("jenga export (encode on the render thread)", n,
        [&] { web::export_session(session, model, scene, (dir / "export1.mp4").string(), one); });
  std::printf("\nexported: %s %dx%d, %lld frames, %.3f s, %llu KB\n", info.codec.c_str(),
              info.width, info.height, static_cast<long long>(info.frames), info.duration_s,
              static_cast<unsigned long long>(fs::file_size(out) / 1024));
  std::printf("load average after: %s\n", load_average().c_str());
  fs::remove_all(dir);
  return 0;
}
