#include "web/session_export.h"

#include <unistd.h>

#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "engine/imaging/png_codec.h"
#include "engine/video/mp4_writer.h"
#include "web/scene_input.h"

namespace jenga::web {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void bad(const std::string& message) {
  throw ExportError(ExportError::Kind::kBadInput, message);
}

// a directory we can create files in; names the path and the reason otherwise
void check_writable_dir(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  const fs::path d = dir.empty() ? fs::path(".") : dir;
  if (!fs::is_directory(d, ec)) bad(what + ": " + d.string() + " is not a directory");
  const fs::path probe = d / (".jenga-write-probe-" + std::to_string(::getpid()));
  {
    std::ofstream f(probe);
    if (!f) bad(what + ": cannot create files in " + d.string());
  }
  fs::remove(probe, ec);
}

// removes what an export made unless released: the .part file, the frames
struct Cleanup {
  std::vector<fs::path> paths;
  bool released = false;
  ~Cleanup() {
    if (released) return;
    std::error_code ec;
    for (const fs::path& p : paths) fs::remove(p, ec);
  }
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string frame_name(int64_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%06lld.png", static_cast<long long>(k));
  return buf;
}

// The render stage of an MP4 export: the replay (the caller's thread) builds
// each frame's scene and hands it over; `workers` threads, each with a
// renderer of its own (an OSMesa context), take the scenes in turn, render
// them and give the pixels to the writer in frame order, whose own thread
// encodes. With two workers one anti-aliases and converts its frame while
// the other's frame rasterises on llvmpipe's threads. Every frame is the
// exact picture of its scene (a renderer's partial redraw gives the pixels of
// drawing it whole), so the video does not depend on which worker drew what.
// A bounded queue keeps the replay at most `depth` frames ahead.
class RenderStage {
 public:
  RenderStage(const RenderOptions& options, Mp4Writer& writer, size_t depth, int workers)
      : options_(options), writer_(writer), depth_(depth) {
    for (int k = 0; k < workers; ++k) threads_.emplace_back([this] { run(); });
  }
  ~RenderStage() {  // without finish(): the frames still queued are dropped
    {
      std::lock_guard lock(mutex_);
      queue_.clear();
      closing_ = true;
      abandoned_ = true;
    }
    cv_.notify_all();
    for (std::thread& t : threads_)
      if (t.joinable()) t.join();
  }
  RenderStage(const RenderStage&) = delete;
  RenderStage& operator=(const RenderStage&) = delete;

  // queues a scene, waiting while the queue is full; rethrows what a render
  // thread met (a renderer or encoder error)
  void push(RenderScene scene) {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return error_ || queue_.size() < depth_; });
    if (error_) std::rethrow_exception(error_);
    queue_.emplace_back(pushed_++, std::move(scene));
    lock.unlock();
    cv_.notify_all();
  }
  // renders and writes everything queued, then stops the threads; rethrows
  void finish() {
    {
      std::lock_guard lock(mutex_);
      closing_ = true;
    }
    cv_.notify_all();
    for (std::thread& t : threads_) t.join();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void run() {
    std::unique_ptr<Renderer> renderer;
    try {
      renderer = std::make_unique<Renderer>(options_);
    } catch (...) {
      fail();
    }
    for (;;) {
      uint64_t frame = 0;
      RenderScene scene;
      {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [&] { return closing_ || !queue_.empty(); });
        if (queue_.empty()) return;  // closing, nothing left
        frame = queue_.front().first;
        scene = std::move(queue_.front().second);
        queue_.pop_front();
      }
      cv_.notify_all();
      std::optional<FrameView> fv;
      if (renderer && !error_) {
        try {
          fv = renderer->render_frame(scene);
        } catch (...) {
          fail();
        }
      }
      // the writer takes the frames in order: wait for this one's turn
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return abandoned_ || written_ == frame; });
      if (abandoned_) return;
      if (fv && !error_) {
        lock.unlock();
        try {
          writer_.write(fv->rgba, PixelLayout::kRgbaBottomUp);
        } catch (...) {
          fail();
        }
        lock.lock();
      }
      ++written_;  // after an error too: the frames behind it drain, the caller throws
      lock.unlock();
      cv_.notify_all();
    }
  }
  void fail() {
    {
      std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
    cv_.notify_all();
  }

  const RenderOptions options_;
  Mp4Writer& writer_;
  const size_t depth_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::pair<uint64_t, RenderScene>> queue_;  // (frame number, scene)
  uint64_t pushed_ = 0, written_ = 0;
  bool closing_ = false, abandoned_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;  // last: started once the members above exist
};

// scenes the replay may build ahead of the renderer
constexpr size_t kRenderQueueDepth = 4;

}  // namespace

uint64_t ExportPlan::step_of(int64_t frame) const {
  const double t = from_s + static_cast<double>(frame) / fps;
  const auto n = static_cast<int64_t>(std::llround(t / dt));
  return static_cast<uint64_t>(std::max<int64_t>(1, n));
}

ExportPlan plan_export(const game::Session& session, const SceneDef& scene,
                       const ExportOptions& o) {
  ExportPlan p;
  const bool mp4 = o.frames_dir.empty();
  // sizes and rates: the video writer's limits (PNG frames need no even sides)
  if (o.width < kMinVideoSide || o.width > kMaxVideoSide || o.height < kMinVideoSide ||
      o.height > kMaxVideoSide)
    bad("size: " + std::to_string(o.width) + "x" + std::to_string(o.height) + " is outside " +
        std::to_string(kMinVideoSide) + ".." + std::to_string(kMaxVideoSide) + " a side");
  if (mp4 && (o.width % 2 || o.height % 2))
    bad("size: " + std::to_string(o.width) + "x" + std::to_string(o.height) +
        " has an odd side (H.264 4:2:0 needs even sides)");
  if (o.fps < kMinVideoFps || o.fps > kMaxVideoFps)
    bad("fps: " + std::to_string(o.fps) + " is outside " + std::to_string(kMinVideoFps) + ".." +
        std::to_string(kMaxVideoFps));
  try {
    o.view.validate();
  } catch (const std::invalid_argument& e) {
    bad(std::string("camera: ") + e.what());
  }
  if (o.crf < 0 || o.crf > 51) bad("crf: must be 0..51");
  if (o.render_workers < 1 || o.render_workers > 4) bad("render_workers: must be 1..4");
  p.dt = scene.physics.dt;
  p.fps = o.fps;
  if (o.source == ExportSource::kMotion && !session.has_motion())
    bad("source: the session holds no recorded motion (format " + std::to_string(session.header.format) +
        ", recorded by " + session.header.build + "); export it by replay");
  p.source = o.source == ExportSource::kReplay || !session.has_motion() ? ExportSource::kReplay
                                                                        : ExportSource::kMotion;
  if (p.source == ExportSource::kMotion) {
    p.end_step = session.motion.back().to_step;
  } else {
    for (const game::SessionEntry& e : session.entries) p.end_step = std::max(p.end_step, e.step);
  }
  p.session_s = static_cast<double>(p.end_step) * p.dt;
  p.from_s = o.from_s;
  p.to_s = o.to_s.value_or(p.session_s);
  if (!std::isfinite(p.from_s) || p.from_s < 0) bad("from: must be a time >= 0 s");
  if (!std::isfinite(p.to_s)) bad("to: must be a finite time");
  // a step's rounding of slack: --to equal to the printed session length is fine
  if (p.to_s > p.session_s + 0.5 * p.dt)
    bad("to: " + std::to_string(p.to_s) + " s is past the session's end (" +
        std::to_string(p.session_s) + " s)");
  p.to_s = std::min(p.to_s, p.session_s);
  if (p.from_s >= p.to_s)
    bad("from: " + std::to_string(p.from_s) + " s is not before to (" + std::to_string(p.to_s) +
        " s)");
  // floor with a tolerance for binary fractions (0.1 s at 30 fps is 3 frames)
  p.frames = static_cast<int64_t>(std::floor((p.to_s - p.from_s) * o.fps + 1e-6));
  if (p.frames < 1)
    bad("from/to: " + std::to_string(p.to_s - p.from_s) + " s holds no frame at " +
        std::to_string(o.fps) + " fps");
  return p;
}

const char* to_string(ExportSource s) {
  switch (s) {
    case ExportSource::kAuto: return "auto";
    case ExportSource::kMotion: return "motion";
    case ExportSource::kReplay: return "replay";
  }
  return "auto";
}

void check_motion(const game::Session& session) {
  try {
    game::MotionTrack track(session.motion);
    for (const game::MotionChunk& c : session.motion) (void)game::decode_motion_chunk(c);
  } catch (const game::MotionError& e) {
    bad(std::string("corrupt: ") + e.what());
  }
}

SceneInput export_scene_input(const game::Game& game, const SceneDef& scene, const ArmModel& model,
                              const Camera& camera) {
  return snapshot_scene_input(game.world().snapshot(), scene, model, game.highlighted(), camera);
}

ExportResult export_session(const game::Session& session, const ArmModel& model,
                            const SceneDef& scene, const std::string& out_path,
                            const ExportOptions& o,
                            const std::function<bool(const ExportProgress&)>& progress) {
  ExportResult result;
  result.plan = plan_export(session, scene, o);
  const ExportPlan& plan = result.plan;
  const bool mp4 = o.frames_dir.empty();
  Cleanup cleanup;
  std::unique_ptr<Mp4Writer> writer;
  std::string part;
  if (mp4) {
    if (out_path.empty()) bad("out: give an output file");
    if (!ends_with(out_path, ".mp4")) bad("out: " + out_path + " must end in .mp4");
    const fs::path out(out_path);
    std::error_code ec;
    if (fs::is_directory(out, ec)) bad("out: " + out_path + " is a directory");
    check_writable_dir(out.parent_path(), "out");
    part = out_path + ".part";
    cleanup.paths.push_back(part);
    VideoOptions vo;
    vo.width = o.width;
    vo.height = o.height;
    vo.fps = o.fps;
    vo.crf = o.crf;
    vo.threaded = o.threaded_encoder;
    // one x264 thread: the replay and the render stage keep the other core
    // busy, and x264's frame threads cost more CPU than they win here (on 2
    // cores a 30 s export took 13.3 s with one, 14.6 s with its own choice)
    vo.threads = 1;
    try {
      writer = std::make_unique<Mp4Writer>(part, vo);
    } catch (const VideoError& e) {
      throw ExportError(ExportError::Kind::kEncoder, e.what());
    }
    result.encoder = writer->encoder_name();
    result.out = out_path;
  } else {
    std::error_code ec;
    fs::create_directories(o.frames_dir, ec);
    check_writable_dir(o.frames_dir, "frames");
    result.encoder = "png";
    result.out = o.frames_dir;
  }

  // MP4: replay here, render on the render stage's thread, encode on the
  // writer's; PNG frames: all on this thread
  std::unique_ptr<RenderStage> stage;
  std::unique_ptr<Renderer> renderer;
  if (mp4)
    stage = std::make_unique<RenderStage>(o.render, *writer, kRenderQueueDepth, o.render_workers);
  else
    renderer = std::make_unique<Renderer>(o.render);
  const Camera camera = orbit_camera(o.view, o.width, o.height);
  ExportProgress prog;
  prog.frames_total = plan.frames;
  prog.steps_total = plan.end_step;
  int64_t next = 0;  // the next frame to render
  result.cut = !session.complete;
  // one frame's picture to the render stage or a PNG file
  auto emit = [&](const SceneInput& input) {
    RenderScene rs = build_scene(input);
    if (mp4) {
      stage->push(std::move(rs));
    } else {
      const fs::path final_name = fs::path(o.frames_dir) / frame_name(next);
      const fs::path tmp = final_name.string() + ".part";
      cleanup.paths.push_back(tmp);
      write_png(tmp.string(), renderer->render(rs));
      fs::rename(tmp, final_name);
      cleanup.paths.push_back(final_name);
    }
    ++next;
    prog.frames_done = next;
    if (progress && !progress(prog)) throw ExportError(ExportError::Kind::kCancelled, "export cancelled");
  };
  auto on_step = [&](const game::Game& g) {
    prog.steps_done = g.world().step_count();
    while (next < plan.frames && plan.step_of(next) == prog.steps_done)
      emit(export_scene_input(g, scene, model, camera));
  };
  try {
    if (plan.source == ExportSource::kMotion) {
      // the recorded motion, drawn as it was: no physics
      check_motion(session);
      game::MotionTrack track(session.motion);
      while (next < plan.frames) {
        const uint64_t n = plan.step_of(next);
        prog.steps_done = n;
        emit(motion_scene_input(track.sample(static_cast<double>(n)), scene, model, camera));
      }
      result.replay.ok = true;
      result.replay.steps = 0;
      result.replay.message = "drawn from the recorded motion";
    } else {
      result.replay = game::replay_session(session, model, scene, on_step);
    }
    if (stage && result.replay.ok) stage->finish();
  } catch (const game::SessionError& e) {
    throw ExportError(ExportError::Kind::kBadInput, std::string(e.kind_name()) + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw ExportError(ExportError::Kind::kBadInput, std::string("session header: ") + e.what());
  } catch (const VideoError& e) {
    throw ExportError(ExportError::Kind::kEncoder, e.what());
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const ExportError*>(&e)) throw;
    throw ExportError(ExportError::Kind::kEncoder, std::string("writing frames: ") + e.what());
  }
  if (!result.replay.ok) throw ExportError(ExportError::Kind::kMismatch, result.replay.message);
  if (next != plan.frames)
    throw ExportError(ExportError::Kind::kMismatch, "the replay ended at step " +
                                                        std::to_string(result.replay.steps) +
                                                        " after " + std::to_string(next) + " of " +
                                                        std::to_string(plan.frames) + " frames");
  if (mp4) {
    try {
      writer->finish();
    } catch (const VideoError& e) {
      throw ExportError(ExportError::Kind::kEncoder, e.what());
    }
    std::error_code ec;
    fs::rename(part, out_path, ec);
    if (ec)
      throw ExportError(ExportError::Kind::kEncoder, "renaming " + part + ": " + ec.message());
  }
  result.frames = next;
  cleanup.released = true;
  return result;
}

}  // namespace jenga::web
