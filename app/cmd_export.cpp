// jenga export: a recorded session as an H.264 MP4 (or PNG frames), replayed
// headless with its hashes checked, every frame rendered by the full renderer.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/command.h"
#include "robots/model_io.h"
#include "web/session_export.h"

namespace jenga::app {

namespace {

struct ExportArgs {
  std::string session;
  std::string out;
  std::string size = "1280x720";
  int fps = 30;
  std::string camera;  // AZ,EL,DIST in degrees and metres
  std::string target;  // X,Y,Z in metres
  std::optional<double> from, to;
  std::string frames;
  int crf = 23;
  bool progress_json = false;
  bool no_encoder_thread = false;
  std::string source = "auto";
  std::string scene;
};

std::string clock_text(double s) {
  const int t = static_cast<int>(std::lround(std::max(0.0, s)));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%d:%02d", t / 60, t % 60);
  return buf;
}

// a one-line bar on a terminal: frames done, rate, time left
class ProgressBar {
 public:
  ProgressBar() : start_(std::chrono::steady_clock::now()) {}
  void update(const web::ExportProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (p.frames_done != p.frames_total && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const double wall = std::chrono::duration<double>(now - start_).count();
    const double rate = wall > 0 ? static_cast<double>(p.frames_done) / wall : 0.0;
    const double left = rate > 0 ? static_cast<double>(p.frames_total - p.frames_done) / rate : 0.0;
    constexpr int kWidth = 30;
    const int filled =
        static_cast<int>(kWidth * p.frames_done / std::max<int64_t>(1, p.frames_total));
    std::fprintf(stderr, "\r[%s%s] %lld/%lld frames  %.1f fps  %s left ",
                 std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(),
                 static_cast<long long>(p.frames_done), static_cast<long long>(p.frames_total),
                 rate, clock_text(left).c_str());
    if (p.frames_done == p.frames_total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  std::chrono::steady_clock::time_point start_, last_;
};

std::function<int()> setup_export(CLI::App& cmd) {
  auto a = std::make_shared<ExportArgs>();
  cmd.add_option("session", a->session, "a session file (JSON Lines) written by play or serve")
      ->required();
  cmd.add_option("out", a->out, "the MP4 to write (not needed with --frames)");
  cmd.add_option("--size", a->size, "frame size WxH (even sides for MP4)")->capture_default_str();
  cmd.add_option("--fps", a->fps, "frames a second")->capture_default_str();
  cmd.add_option("--camera", a->camera,
                 "orbit camera AZ,EL,DIST (degrees, degrees, metres); the stream's by default");
  cmd.add_option("--target", a->target, "the point the orbit camera looks at, X,Y,Z (m)");
  cmd.add_option("--from", a->from, "start, s of simulated time (default 0)");
  cmd.add_option("--to", a->to, "end, s of simulated time (default: the session's end)");
  cmd.add_option("--frames", a->frames, "write PNG frames into this directory instead of an MP4");
  cmd.add_option("--crf", a->crf, "x264 quality, 0 (lossless) .. 51")->capture_default_str();
  cmd.add_flag("--progress-json", a->progress_json,
               "progress as JSON lines on stdout (for the server's jobs)");
  cmd.add_option("--source", a->source,
                 "where the frames come from: auto (the recorded motion when the session has it), "
                 "motion, or replay (re-simulate with this build, hashes checked)")
      ->capture_default_str();
  cmd.add_option("--scene", a->scene, "the scene file to draw (and replay) with; the built-in one by default");
  cmd.add_flag("--no-encoder-thread", a->no_encoder_thread,
               "render and encode on one thread (for the benchmark)");
  return [a] {
    if (a->out.empty() && a->frames.empty()) throw BadInput("give OUT.mp4 or --frames DIR");
    if (!a->out.empty() && !a->frames.empty())
      throw BadInput("give OUT.mp4 or --frames DIR, not both");
    web::ExportOptions o;
    const auto wh = parse_numbers(a->size, 'x', 2, "--size");
    if (wh[0] != std::floor(wh[0]) || wh[1] != std::floor(wh[1]) || wh[0] < 1 || wh[1] < 1 ||
        wh[0] > 1e5 || wh[1] > 1e5)
      throw BadInput("--size: '" + a->size + "' is not a size in whole pixels");
    o.width = static_cast<int>(wh[0]);
    o.height = static_cast<int>(wh[1]);
    o.fps = a->fps;
    o.crf = a->crf;
    if (!a->camera.empty()) {
      const auto c = parse_numbers(a->camera, ',', 3, "--camera");
      o.view.azimuth = c[0] * M_PI / 180.0;
      o.view.elevation = c[1] * M_PI / 180.0;
      o.view.distance = c[2];
    }
    if (!a->target.empty()) {
      const auto t = parse_numbers(a->target, ',', 3, "--target");
      o.view.target_W = Eigen::Vector3d(t[0], t[1], t[2]);
    }
    if (a->from) o.from_s = *a->from;
    o.to_s = a->to;
    o.frames_dir = a->frames;
    o.threaded_encoder = !a->no_encoder_thread;
    if (a->source == "auto") o.source = web::ExportSource::kAuto;
    else if (a->source == "motion") o.source = web::ExportSource::kMotion;
    else if (a->source == "replay") o.source = web::ExportSource::kReplay;
    else throw BadInput("--source: '" + a->source + "' is not auto, motion or replay");
    const SceneDef scene = scene_or_default(a->scene);

    game::Session session;
    try {
      // a session cut by a crash is drawn up to its last recorded frame
      session = game::read_session(a->session, /*allow_truncated=*/true);
    } catch (const game::SessionError& e) {
      throw BadInput(std::string(e.kind_name()) + ": " + e.what());
    }
    // the options are checked before the replay starts
    try {
      web::plan_export(session, scene, o);
    } catch (const web::ExportError& e) {
      throw BadInput(std::string("--") + e.what());
    }
    const bool bar = !a->progress_json && ::isatty(STDERR_FILENO);
    ProgressBar progress_bar;
    auto progress = [&](const web::ExportProgress& p) {
      if (a->progress_json)
        std::cout << nlohmann::json({{"frames_done", p.frames_done},
                                     {"frames_total", p.frames_total},
                                     {"steps_done", p.steps_done},
                                     {"steps_total", p.steps_total}})
                         .dump()
                  << std::endl;
      else if (bar)
        progress_bar.update(p);
      return true;
    };
    const auto wall0 = std::chrono::steady_clock::now();
    web::ExportResult r;
    try {
      r = web::export_session(session, default_arm_model(), scene, a->out, o, progress);
    } catch (const web::ExportError& e) {
      if (bar) std::fprintf(stderr, "\n");
      if (e.kind() == web::ExportError::Kind::kBadInput) throw BadInput(e.what());
      std::cerr << "jenga export: " << e.what() << "\n";
      if (a->progress_json) std::cout << nlohmann::json({{"error", e.what()}}).dump() << std::endl;
      return kExitFailure;
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const double video_s = static_cast<double>(r.frames) / o.fps;
    nlohmann::json out = {{"ok", true},
                          {"out", r.out},
                          {"encoder", r.encoder},
                          {"width", o.width},
                          {"height", o.height},
                          {"fps", o.fps},
                          {"frames", r.frames},
                          {"from", r.plan.from_s},
                          {"to", r.plan.to_s},
                          {"video_seconds", video_s},
                          {"source", web::to_string(r.plan.source)},
                          {"recorded_by", session.header.build},
                          {"format", session.header.format},
                          {"cut", r.cut},
                          {"steps", r.replay.steps},
                          {"hashes_checked", r.replay.hashes_checked},
                          {"wall_seconds", wall},
                          {"real_time_factor", video_s / std::max(wall, 1e-9)}};
    if (a->progress_json) out["done"] = true;
    std::cout << out.dump() << std::endl;
    return kExitOk;
  };
}

const bool kExport = register_command(
    {"export", "render a recorded session to an H.264 MP4 (or PNG frames), hashes checked", 42,
     setup_export});

}  // namespace

}  // namespace jenga::app
