// Issues 8 and 19's benchmark: export a 30 s session at 1280x720, 30 fps
// (900 frames, the product defaults) and report the ratio to real time, drawn
// from the recorded motion (format 2, no physics; target >= 3x real time on 2
// cores) beside the same export by re-simulation (`--source replay`, issue 8's
// target >= 2x), and beside the anchor a user would otherwise reach for: the
// same frames, as raw RGB down a pipe, encoded by the ffmpeg program with
// libx264 (same preset and crf as ours).
//
//   export_bench [SECONDS] [SEED]   (default 30 s, seed 20261220; a shorter
//                                    run for a quick look, another seed for
//                                    another game)
//
// The session is played and recorded here, by the game (18 levels, the
// robots' own choice of block each turn from SEED), in a child process. Then,
// on that session:
//   0. the two exports as a user's `jenga export` runs them, each in a fresh
//      child process: from the recorded motion (the default) and by
//      re-simulation (--source replay); render and encode each on threads of
//      their own. Their wall times, real-time factors and ratio are the
//      headline, summed up again at the end
//   1. the anchors: motion + render and replay + render piped into ffmpeg
//   2. the frame sources alone, no pictures: the motion decoded and sampled;
//      the replay (physics, hash checks)
//   3. each source + render: the renderer's share (stream settings)
//   4. encode only: 90 rendered frames cycled to the length, through our
//      Mp4Writer and through `ffmpeg -f rawvideo ... -i -` from a pipe
//   5. the motion export with the encoder on the render thread
// CPU seconds count every thread (and ffmpeg's or the export's, as a child):
// with 2 cores the best wall time is about half of them.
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
#include "web/scene_input.h"
#include "web/session_export.h"

namespace {

using namespace jenga;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kWidth = 1280, kHeight = 720, kFps = 30, kCrf = 23;
const char* kPreset = "veryfast";
constexpr uint64_t kDefaultSeed = 20261220;
constexpr double kMotionTarget = 3.0;  // x real time, issue 19
constexpr double kReplayTarget = 2.0;  // x real time, issue 8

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

// runs `body` in a child process (a fresh one, as `jenga export` is: the
// parent has started no thread yet); false when it failed
bool run_in_child(const std::function<void()>& body) {
  std::fflush(stdout);
  const pid_t child = ::fork();
  if (child == 0) {
    try {
      body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "export_bench: %s\n", e.what());
      std::_Exit(1);
    }
    std::_Exit(0);
  }
  int status = 0;
  return child > 0 && ::waitpid(child, &status, 0) == child && WIFEXITED(status) &&
         WEXITSTATUS(status) == 0;
}

void in_child(const std::string& what, const std::function<void()>& body) {
  if (!run_in_child(body)) throw std::runtime_error(what + " failed");
}

// a session of at least `seconds`: one player, the robots' own choice of
// block each turn (deterministic from the seed), idle steps between turns
void record_session(const std::string& path, double seconds, uint64_t seed) {
  game::GameOptions o;
  o.levels = 18;
  o.seed = seed;
  o.record_path = path;
  game::Game g(default_arm_model(), default_scene_def(), o);
  const uint64_t steps = static_cast<uint64_t>(seconds / g.world().dt()) + 1;
  while (g.world().step_count() < steps) {
    if (!g.busy() && !g.over())
      if (const auto b = g.autoplay_choice()) g.select(*b);
    g.step();
  }
  g.close_session();
}

// the session file's bytes: the motion lines, and all of it
struct FileSize {
  uintmax_t motion = 0, total = 0;
};
FileSize session_size(const std::string& path) {
  FileSize s;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);)
    if (l.find("\"type\":\"motion\"") != std::string::npos) s.motion += l.size() + 1;
  s.total = fs::file_size(path);
  return s;
}

// the export's frames from the plan's source, rendered as the export renders
// them, each handed to `on_frame` with the renderer that drew it
void render_frames(const game::Session& session, const ArmModel& model, const SceneDef& scene,
                   const web::ExportOptions& o, const web::ExportPlan& plan,
                   const std::function<void(const FrameView&, const Renderer&)>& on_frame) {
  Renderer renderer(o.render);
  const Camera camera = orbit_camera(o.view, o.width, o.height);
  if (plan.source == web::ExportSource::kMotion) {
    const game::MotionTrack track(session.motion);
    for (int64_t k = 0; k < plan.frames; ++k) {
      const game::MotionFrame f = track.sample(static_cast<double>(plan.step_of(k)));
      on_frame(renderer.render_frame(build_scene(web::motion_scene_input(f, scene, model, camera))),
               renderer);
    }
    return;
  }
  int64_t next = 0;
  game::replay_session(session, model, scene, [&](const game::Game& g) {
    while (next < plan.frames && plan.step_of(next) == g.world().step_count()) {
      on_frame(renderer.render_frame(build_scene(web::export_scene_input(g, scene, model, camera))),
               renderer);
      ++next;
    }
  });
}

struct Row {
  std::string name;
  double wall = 0, cpu = 0;
  int64_t frames = 0;
  double video_s = 0;
  double real_time() const { return video_s / wall; }
};

void print(const Row& r) {
  std::printf("%-50s %8.2f s wall %8.2f s cpu %6.1f fps %6.2fx real time\n", r.name.c_str(), r.wall,
              r.cpu, r.frames / r.wall, r.real_time());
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

// where the frames' render time went, summed over an export's frames
struct RenderStats {
  int64_t frames = 0;
  int64_t reused = 0;  // frames whose scene was the one before: not drawn again
  RenderTimings sum;
  double redrawn = 0.0;
  int64_t whole = 0;  // frames drawn whole (the view or the shadow map's frame changed)
  void add(const RenderTimings& t) {
    ++frames;
    reused += t.reused ? 1 : 0;
    sum.submit_ms += t.submit_ms;
    sum.execute_ms += t.execute_ms;
    sum.post_aa_ms += t.post_aa_ms;
    redrawn += t.redrawn;
    whole += !t.reused && t.redrawn == 1.0 ? 1 : 0;
  }
  void print(const std::string& what, const Row& row) const {
    const double nf = static_cast<double>(frames);
    std::printf("%-50s %8.1f ms a frame, %lld of %lld frames unchanged (reused)\n",
                ("  " + what + ", per frame").c_str(), 1e3 * row.wall / nf,
                static_cast<long long>(reused), static_cast<long long>(frames));
    std::printf(
        "%-50s %8.2f ms submit, %.2f ms raster + read-back, %.2f ms AA; "
        "%.0f %% of the pixels drawn again, %lld frames whole\n",
        "  render, per frame", sum.submit_ms / nf, sum.execute_ms / nf, sum.post_aa_ms / nf,
        100.0 * redrawn / nf, static_cast<long long>(whole));
  }
};

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 30.0;
  const uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : kDefaultSeed;
  if (!(seconds > 0)) {
    std::fprintf(stderr, "usage: export_bench [SECONDS > 0] [SEED]\n");
    return 2;
  }
  const fs::path dir =
      fs::temp_directory_path() / ("jenga_export_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::printf("export_bench: %.0f s session (seed %llu), %dx%d at %d fps, x264 %s crf %d\n",
              seconds, static_cast<unsigned long long>(seed), kWidth, kHeight, kFps, kPreset, kCrf);
  std::printf("machine: %s\nload average before: %s\n", bench::machine_description().c_str(),
              load_average().c_str());

  // recorded in a child process, and the two headline exports each run in a
  // child of their own: each starts in a process that has run nothing else
  // yet, as `jenga export` does (after playing the session in-process the
  // same export ran 15-20 % slower)
  const std::string session_path = (dir / "s.jsonl").string();
  const auto rec0 = Clock::now();
  if (!run_in_child([&] { record_session(session_path, seconds, seed); })) {
    std::fprintf(stderr, "export_bench: recording the session failed\n");
    return 1;
  }
  const double rec_wall = seconds_since(rec0);
  const game::Session session = game::read_session(session_path);
  const FileSize size = session_size(session_path);
  std::printf(
      "session: %.1f s simulated, played and recorded in %.1f s; %.2f MB (motion %.2f MB in %zu "
      "chunks, "
      "the rest %.2f MB)\n\n",
      static_cast<double>(session.last_step()) * default_scene_def().physics.dt, rec_wall,
      static_cast<double>(size.total) / 1e6, static_cast<double>(size.motion) / 1e6,
      session.motion.size(), static_cast<double>(size.total - size.motion) / 1e6);
  const SceneDef scene = default_scene_def();
  const ArmModel& model = default_arm_model();
  web::ExportOptions motion_o;
  motion_o.width = kWidth;
  motion_o.height = kHeight;
  motion_o.fps = kFps;
  motion_o.crf = kCrf;
  motion_o.to_s = seconds;
  motion_o.source = web::ExportSource::kMotion;
  web::ExportOptions replay_o = motion_o;
  replay_o.source = web::ExportSource::kReplay;
  const web::ExportPlan motion_plan = web::plan_export(session, scene, motion_o);
  const web::ExportPlan replay_plan = web::plan_export(session, scene, replay_o);
  const int64_t n = motion_plan.frames;
  if (replay_plan.frames != n) {
    std::fprintf(stderr, "export_bench: the motion has %lld frames, the replay %lld\n",
                 static_cast<long long>(n), static_cast<long long>(replay_plan.frames));
    return 1;
  }

  // 0. end to end, each in a fresh process as a user runs it
  const std::string out = (dir / "export.mp4").string();
  const Row motion = timed("jenga export, from the recorded motion", n, [&] {
    in_child("the motion export",
             [&] { web::export_session(session, model, scene, out, motion_o); });
  });
  const Row replay = timed("jenga export --source replay (re-simulated)", n, [&] {
    in_child("the replay export", [&] {
      web::export_session(session, model, scene, (dir / "export_replay.mp4").string(), replay_o);
    });
  });
  std::printf("%-50s %8.2fx faster (replay wall / motion wall)\n\n", "  motion vs replay",
              replay.wall / motion.wall);
  const VideoInfo info = probe_video(out);

  // 1. the anchors: the same frames piped into ffmpeg
  for (const web::ExportPlan* plan : {&motion_plan, &replay_plan}) {
    const web::ExportOptions& o = plan == &motion_plan ? motion_o : replay_o;
    timed(std::string(plan == &motion_plan ? "motion" : "replay") +
              " + render | ffmpeg pipe (anchor)",
          n, [&] {
            FILE* p = open_ffmpeg((dir / "pipe.mp4").string());
            render_frames(session, model, scene, o, *plan,
                          [&](const FrameView& f, const Renderer&) {
                            const Image img = to_image(f);
                            fwrite(img.rgb.data(), 1, img.rgb.size(), p);
                          });
            close_ffmpeg(p);
          });
  }
  std::printf("\n");

  // 2. the frame sources alone
  timed("motion only (decode, sample, scene input)", n, [&] {
    const game::MotionTrack track(session.motion);
    const Camera camera = orbit_camera(motion_o.view, kWidth, kHeight);
    size_t blocks = 0;
    for (int64_t k = 0; k < n; ++k)
      blocks += build_scene(web::motion_scene_input(
                                track.sample(static_cast<double>(motion_plan.step_of(k))), scene,
                                model, camera))
                    .drawables.size();
    if (blocks == 0) throw std::runtime_error("the motion drew nothing");
  });
  timed("replay only (physics, hashes)", n, [&] {
    const auto r = game::replay_session(session, model, scene);
    if (!r.ok) throw std::runtime_error(r.message);
  });
  std::printf("\n");

  // 3. each source + render, keeping 90 frames of the replay for the encode-only runs
  std::vector<std::vector<uint8_t>> kept;  // RGB top-down
  const int64_t keep_every = std::max<int64_t>(1, n / 90);
  for (const web::ExportPlan* plan : {&motion_plan, &replay_plan}) {
    const bool from_motion = plan == &motion_plan;
    RenderStats stats;
    const Row render =
        timed(std::string(from_motion ? "motion" : "replay") + " + render (no encode)", n, [&] {
          render_frames(session, model, scene, from_motion ? motion_o : replay_o, *plan,
                        [&](const FrameView& f, const Renderer& renderer) {
                          if (!from_motion && stats.frames % keep_every == 0 && kept.size() < 90)
                            kept.push_back(to_image(f).rgb);
                          stats.add(renderer.last_timings());
                        });
        });
    stats.print(from_motion ? "motion + render" : "replay + render", render);
  }
  std::printf("\n");

  // 4. encode only, the same frames cycled to the same count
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

  // 5. the encoder on the render thread (later in the process: the heap holds the kept frames)
  web::ExportOptions one = motion_o;
  one.threaded_encoder = false;
  timed("jenga export, motion (encode on the render thread)", n,
        [&] { web::export_session(session, model, scene, (dir / "export1.mp4").string(), one); });

  std::printf("\nexported: %s %dx%d, %lld frames, %.3f s, %llu KB\n", info.codec.c_str(),
              info.width, info.height, static_cast<long long>(info.frames), info.duration_s,
              static_cast<unsigned long long>(fs::file_size(out) / 1024));
  std::printf("machine: %s\n", bench::machine_description().c_str());
  std::printf("from the recorded motion: %.2f s wall, %.2fx real time (target >= %.0fx: %s)\n",
              motion.wall, motion.real_time(), kMotionTarget,
              motion.real_time() >= kMotionTarget ? "met" : "MISSED");
  std::printf("re-simulated:             %.2f s wall, %.2fx real time (target >= %.0fx: %s)\n",
              replay.wall, replay.real_time(), kReplayTarget,
              replay.real_time() >= kReplayTarget ? "met" : "MISSED");
  std::printf("motion / replay:          %.2fx the speed\n", replay.wall / motion.wall);
  std::printf("load average after: %s\n", load_average().c_str());
  fs::remove_all(dir);
  return 0;
}
