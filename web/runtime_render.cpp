// The render side of GameRuntime (web/runtime.h): the render thread that
// draws the latest snapshot for the stream and the one-off pictures, and what
// lab mode draws over it. Split from runtime.cpp, which holds the sim side.
#include "web/runtime.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "engine/imaging/jpeg.h"
#include "engine/render/renderer.h"
#include "engine/render/scene_builder.h"
#include "robots/kinematics.h"
#include "web/scene_input.h"

namespace jenga::web {

namespace {

using Clock = std::chrono::steady_clock;

// the render threads run at a lower priority than the simulations: when the
// CPU runs short, frames drop, and the sims keep real time
constexpr int kRenderNice = 10;
// an own view's frames: at least one in this many periods (5 fps at 30)
// however short the CPU
constexpr double kMaxOwnViewWait = 6.0;

bool same_view(const OrbitView& a, const OrbitView& b) {
  return a.target_W == b.target_W && a.azimuth == b.azimuth && a.elevation == b.elevation &&
         a.distance == b.distance && a.vfov == b.vfov;
}

int round16(double v) { return static_cast<int>(std::lround(v / 16.0)) * 16; }

}  // namespace

StreamSize stream_size(int width, int height) {
  // scaled evenly (the picture keeps its shape) into the limits, then rounded
  double w = std::max(width, 1), h = std::max(height, 1);
  const double k = std::min({1.0, kMaxStreamWidth / w, kMaxStreamHeight / h, std::sqrt(kMaxStreamPixels / (w * h))});
  w *= k;
  h *= k;
  StreamSize s{std::min(round16(w), kMaxStreamWidth), std::min(round16(h), kMaxStreamHeight)};
  s.width = std::max(s.width, kMinStreamSide);
  s.height = std::max(s.height, kMinStreamSide);
  return s;
}

Camera picture_camera(OrbitView view, int width, int height) {
  constexpr double kWide = 16.0 / 9.0;
  constexpr double kMaxVfov = 1.9;  // rad (109 deg): a very tall picture stops widening here
  const double aspect = static_cast<double>(width) / height;
  if (aspect < kWide)
    view.vfov = std::min(kMaxVfov, 2.0 * std::atan(std::tan(0.5 * view.vfov) * kWide / aspect));
  return orbit_camera(view, width, height);
}

std::shared_ptr<StreamSlot> GameRuntime::open_stream(const std::string& viewer, StreamSize size) {
  auto slot = std::make_shared<StreamSlot>();
  slot->viewer = viewer;
  slot->size = size;
  slot->canvas = next_canvas_.fetch_add(1);
  if (!viewer.empty()) viewers_.opened(viewer, size.width, size.height);
  {
    std::lock_guard lock(streams_mutex_);
    streams_.push_back(slot);
  }
  frames_.add_viewer();  // wakes the render thread
  return slot;
}

void GameRuntime::close_stream(const std::shared_ptr<StreamSlot>& slot) {
  {
    std::lock_guard lock(streams_mutex_);
    streams_.erase(std::remove(streams_.begin(), streams_.end(), slot), streams_.end());
  }
  if (!slot->viewer.empty()) viewers_.closed(slot->viewer);
  frames_.remove_viewer();
}

std::shared_ptr<Playback> GameRuntime::playback_of(const std::string& viewer) const {
  std::lock_guard lock(playback_mutex_);
  const auto it = playbacks_.find(viewer);
  return it == playbacks_.end() ? nullptr : it->second;
}

void GameRuntime::set_playback(const std::string& viewer, std::shared_ptr<Playback> playback) {
  {
    std::lock_guard lock(playback_mutex_);
    if (playback) playbacks_[viewer] = std::move(playback);
    else playbacks_.erase(viewer);
  }
}

void GameRuntime::forget_playbacks() {
  std::lock_guard lock(playback_mutex_);
  for (auto it = playbacks_.begin(); it != playbacks_.end();)
    it = viewers_.contains(it->first) ? std::next(it) : playbacks_.erase(it);
}

std::optional<FrameRecord> GameRuntime::frame(uint64_t id) const {
  std::lock_guard lock(streams_mutex_);
  // ids rise along the deque: a binary search
  const auto it = std::lower_bound(sent_frames_.begin(), sent_frames_.end(), id,
                                   [](const FrameRecord& r, uint64_t v) { return r.id < v; });
  if (it == sent_frames_.end() || it->id != id) return std::nullopt;
  return *it;
}

void GameRuntime::record_sent(FrameRecord record) {
  std::lock_guard lock(streams_mutex_);
  sent_frames_.push_back(std::move(record));
  while (sent_frames_.size() > kKeptFrames) sent_frames_.pop_front();
}

uint64_t GameRuntime::picture_generation(const Published& p) {
  PictureOf now{p.rest_key, p.game_id, p.game.highlighted(), p.hints_on, p.hints.get()};
  if (!(now == picture_of_)) {
    picture_of_ = std::move(now);
    ++picture_gen_;
  }
  return picture_gen_;
}

bool GameRuntime::draw_streams(Renderer& renderer, JpegEncoder& encoder, uint64_t& frame_seq, bool tick,
                               Clock::time_point ticked) {
  const auto start = Clock::now();
  const std::chrono::duration<double> period(1.0 / options_.stream_fps);
  std::vector<std::shared_ptr<StreamSlot>> slots;
  {
    std::lock_guard lock(streams_mutex_);
    slots = streams_;
  }
  const auto p = published();
  const uint64_t overlay = overlay_seq_.load();
  const uint64_t picture = picture_generation(*p);
  const OrbitView room_view = view();
  // the streams that need a new frame, grouped by what they show: one render
  // for every group of equal views and sizes
  // (a viewer watching a recording shows its own clock's frame of it)
  struct Group {
    OrbitView view;
    StreamSize size;
    uint64_t canvas = 0;  // its first stream's
    bool own = false;
    std::vector<StreamSlot*> slots;
    std::shared_ptr<Playback> playback;  // nullptr: the live game
    double t = 0;                        // s into the recording
    Clock::time_point last_drawn;        // the longest-waiting stream's last frame
  };
  std::vector<Group> groups;
  // the streams whose picture has not changed since their last frame: that
  // frame again, under a new id (the stream keeps its rate, a click on it
  // picks with its camera), without drawing or encoding
  std::vector<StreamSlot*> repeats;
  for (const auto& slot : slots) {
    const std::optional<OrbitView> own = slot->viewer.empty() ? std::nullopt : viewers_.view_of(slot->viewer);
    const OrbitView v = own ? *own : room_view;
    const std::shared_ptr<Playback> playback = slot->viewer.empty() ? nullptr : playback_of(slot->viewer);
    const double t = playback ? playback->position(start) : 0.0;
    // a render of its own (a camera or a recording of its own): gives way first
    const bool distinct = own.has_value() || playback != nullptr;
    const bool stale = !slot->drawn || slot->drawn_playback != playback.get() || !same_view(v, slot->drawn_view) ||
                       (playback ? slot->drawn_t != t : slot->drawn_picture != picture || slot->drawn_overlay != overlay);
    // a frame a period: the shared views' on the tick, an own view's when
    // its turn comes (a new picture on a tick only if it has waited too long)
    const bool due = distinct ? slot->last_drawn < ticked : tick;
    if (!stale) {
      if (due) repeats.push_back(slot.get());
      continue;
    }
    if (!due || (distinct && tick && start - slot->last_drawn < kMaxOwnViewWait * period)) continue;
    auto g = std::find_if(groups.begin(), groups.end(), [&](const Group& x) {
      return x.size.width == slot->size.width && x.size.height == slot->size.height && same_view(x.view, v) &&
             x.playback == playback && x.t == t;
    });
    if (g == groups.end()) {
      groups.push_back({v, slot->size, slot->canvas, distinct, {}, playback, t, slot->last_drawn});
      g = groups.end() - 1;
    }
    g->slots.push_back(slot.get());
    g->last_drawn = std::min(g->last_drawn, slot->last_drawn);
  }
  // the shared views, then of the own ones the longest waiting (between
  // ticks; on a tick all those overdue)
  std::stable_sort(groups.begin(), groups.end(), [](const Group& a, const Group& b) {
    if (a.own != b.own) return !a.own;
    return a.own && a.last_drawn < b.last_drawn;
  });
  if (!tick && groups.size() > 1) groups.resize(1);
  bool drew_own = false;
  JpegOptions jpeg;
  jpeg.quality = options_.jpeg_quality;
  for (const Group& g : groups) {
    try {
      const Camera cam = picture_camera(g.view, g.size.width, g.size.height);
      const FrameView fv = renderer.render_frame(
          build_scene(g.playback ? motion_scene_input(g.playback->frame_at(g.t), scene_, model_, cam)
                                 : scene_input(*p, cam)),
          g.canvas);
      if (std::find(drawn_canvases_.begin(), drawn_canvases_.end(), g.canvas) == drawn_canvases_.end())
        drawn_canvases_.push_back(g.canvas);
      auto frame = std::make_shared<Frame>();
      frame->jpeg = encoder.encode_pixels(fv.rgba, fv.width, fv.height, 4, true, jpeg);
      frame->width = fv.width;
      frame->height = fv.height;
      frame->seq = ++frame_seq;
      record_sent({frame->seq, cam, p, g.playback != nullptr});
      // counted before a viewer can have the frame
      renders_.fetch_add(1);
      redrawn_ppm_.fetch_add(static_cast<uint64_t>(std::lround(renderer.last_timings().redrawn * 1e6)));
      draws_.fetch_add(g.slots.size());
      for (StreamSlot* s : g.slots) {
        s->hub.publish(frame);
        s->drawn = true;
        s->drawn_picture = picture;
        s->drawn_overlay = overlay;
        s->drawn_view = g.view;
        s->drawn_camera = cam;
        s->drawn_playback = g.playback.get();
        s->drawn_t = g.t;
        s->last_drawn = start;
      }
      drew_own = drew_own || g.own;
    } catch (const std::exception& e) {
      // tried again next period, not at once
      for (StreamSlot* s : g.slots) s->last_drawn = start;
      events_.publish("error", nlohmann::json({{"message", std::string("render: ") + e.what()}}).dump());
    }
  }
  // the unchanged pictures: one new frame for every frame shared by streams
  std::vector<std::pair<const Frame*, std::shared_ptr<Frame>>> again;
  for (StreamSlot* s : repeats) {
    const std::shared_ptr<const Frame> last = s->hub.latest();
    if (!last) continue;
    auto it = std::find_if(again.begin(), again.end(), [&](const auto& x) { return x.first == last.get(); });
    if (it == again.end()) {
      auto frame = std::make_shared<Frame>(*last);
      frame->seq = ++frame_seq;
      record_sent({frame->seq, s->drawn_camera, p, s->drawn_playback != nullptr});
      again.emplace_back(last.get(), std::move(frame));
      it = again.end() - 1;
      repeats_.fetch_add(1);
    }
    draws_.fetch_add(1);
    s->hub.publish(it->second);
    s->last_drawn = start;
  }
  // the canvases of streams that closed
  std::erase_if(drawn_canvases_, [&](uint64_t c) {
    const bool open = std::any_of(slots.begin(), slots.end(), [&](const auto& s) { return s->canvas == c; });
    if (!open) renderer.drop_canvas(c);
    return !open;
  });
  return drew_own;
}

std::future<Image> GameRuntime::render_once(const OrbitView& view, int width, int height) {
  auto job = std::make_shared<RenderJob>();
  job->view = view;
  job->width = width;
  job->height = height;
  std::future<Image> f = job->done.get_future();
  std::lock_guard lock(render_mutex_);
  if (!rendering_) {
    job->done.set_exception(std::make_exception_ptr(RenderUnavailable("no render thread runs")));
    return f;
  }
  render_jobs_.push_back(job);
  frames_.add_viewer();  // wakes the render thread; released when served or failed
  return f;
}

void GameRuntime::end_rendering(const std::string& why) {
  std::lock_guard lock(render_mutex_);
  rendering_ = false;
  // under the same lock as render_once's check: every job is either failed
  // here or refused there, none is left for an HTTP thread to wait on
  for (const auto& job : render_jobs_) {
    job->done.set_exception(std::make_exception_ptr(RenderUnavailable(why)));
    frames_.remove_viewer();
  }
  render_jobs_.clear();
}

void GameRuntime::add_lab_overlays(const Published& p, SceneInput& in) const {
  const LabOverlays lab = overlays();
  // colours of the overlays: each arm its own sphere colour, the axes yellow
  const Color kSphereColor[kNumArms] = {{1.0f, 0.35f, 0.3f}, {0.3f, 0.85f, 0.45f}};
  const Color kAxisColor{1.0f, 0.85f, 0.2f};
  const Color kTraceColor{1.0f, 0.45f, 0.1f};
  constexpr double kAxisHalfLength = 0.12;  // m each side of the joint point: out of the link
  for (int a = 0; a < kNumArms; ++a) {
    const JointVector& q = p.snapshot.arms[a].joints.q;
    const Eigen::Isometry3d& X_WB = scene_.arms[a].X_WB;
    if (lab.spheres[a]) {
      for (const planners::Ball& b : planners::world_balls(*spheres_[a], X_WB, q)) {
        SphereOverlay s;
        s.center_W = b.c;
        s.radius = b.r;
        s.color = kSphereColor[a];
        s.alpha = 0.35f;
        in.spheres.push_back(s);
      }
    }
    if (lab.screw_axes[a]) {
      // the space-frame screw axis of joint i at q: its home axis (a_i through
      // p_i) moved by e^[S1]q1 ... e^[Si]qi, in the world through the base
      const planners::BodyFrames frames = planners::body_frames(model_, X_WB, q);
      for (int i = 0; i < kNumJoints; ++i) {
        const Eigen::Vector3d c = frames.apply(i + 1, model_.joint_point[i]);
        const Eigen::Vector3d d = frames.R[i + 1] * model_.joint_axis[i];
        Polyline line;
        line.points_W = {c - kAxisHalfLength * d, c + kAxisHalfLength * d};
        line.radius = 0.002;
        line.color = kAxisColor;
        in.paths.push_back(line);
      }
    }
  }
  for (const LabOverlays::Ghost& g : lab.ghosts) {
    GhostArm ghost;
    const int a = arm_index(g.arm);
    ghost.arm.name = scene_.arms[a].name;
    ghost.arm.tool = scene_.arms[a].tool;
    ghost.arm.X_WB = scene_.arms[a].X_WB;
    ghost.arm.q = g.q;
    in.ghosts.push_back(ghost);
  }
  if (lab.trace) {
    const uint64_t id = lab.trace_plan ? lab.trace_plan : latest_plan();
    if (const auto trace = plans_->trace(id); trace && trace->size() >= 2) {
      Polyline line;
      line.points_W = *trace;
      line.radius = 0.002;
      line.color = kTraceColor;
      in.paths.push_back(line);
    }
  }
}

SceneInput GameRuntime::scene_input(const Published& p, const Camera& camera) const {
  SceneInput in = snapshot_scene_input(p.snapshot, scene_, model_, p.game.highlighted(), camera);
  add_lab_overlays(p, in);
  if (p.hints_on && p.hints) {
    // the hints' risk colours: green clean, amber tight or risky, red falls
    for (const auto& [block, h] : p.hints->hints) {
      Color c = palette::kHintFailed;
      switch (h.prediction) {
        case game::Prediction::kClean: c = palette::kHintClean; break;
        case game::Prediction::kTight:
        case game::Prediction::kRisky: c = palette::kHintRisky; break;
        case game::Prediction::kFalls: c = palette::kHintFalls; break;
        case game::Prediction::kFailed: break;
      }
      in.block_colors.emplace_back(block, c);
    }
  }
  return in;
}

void GameRuntime::render_loop() {
  // a thread's own nice value (Linux), before the renderer exists: the
  // rasterizer's threads that llvmpipe starts with the first context inherit
  // it, and the sims keep theirs
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), kRenderNice);
  std::unique_ptr<Renderer> renderer;
  try {
    renderer = std::make_unique<Renderer>();
  } catch (const std::exception& e) {
    std::cerr << "jenga serve: renderer unavailable: " << e.what() << "\n";
    end_rendering(std::string("the renderer is unavailable: ") + e.what());
    return;
  }
  JpegEncoder encoder;
  uint64_t frame_seq = 0;
  const auto period = std::chrono::duration<double>(1.0 / options_.stream_fps);
  auto next = Clock::now();
  Clock::time_point ticked{};  // the latest tick
  while (true) {
    // one-off pictures first
    std::shared_ptr<RenderJob> job;
    {
      std::lock_guard lock(render_mutex_);
      // a closed hub (stop(), or Server::stop() ending the streams) ends the
      // loop: wait_for_viewer returns at once from then on, so going on would
      // spin. Checked under the jobs' lock: a job queued after the close is
      // failed by end_rendering, never drawn
      if (stop_ || frames_.closed()) break;
      if (!render_jobs_.empty()) {
        job = render_jobs_.front();
        render_jobs_.pop_front();
      }
    }
    if (job) {
      try {
        const auto p = published();
        job->done.set_value(renderer->render(build_scene(scene_input(*p, picture_camera(job->view, job->width, job->height)))));
      } catch (...) {
        job->done.set_exception(std::current_exception());
      }
      frames_.remove_viewer();
      continue;
    }
    if (!frames_.wait_for_viewer(std::chrono::milliseconds(100))) continue;
    // the shared views on the ticks of the stream rate, the own views in the time between
    const auto now = Clock::now();
    const bool tick = now >= next;
    if (tick) {
      ticked = now;
      next += std::chrono::duration_cast<Clock::duration>(period);
      // more than a period late: the next tick at once (it makes up the one
      // missed, so the rate holds on average), then on the period again
      if (next < now) next = now;
    }
    if (!draw_streams(*renderer, encoder, frame_seq, tick, ticked) && !tick) std::this_thread::sleep_until(next);
  }
  end_rendering("the server is stopping");
}

}  // namespace jenga::web
