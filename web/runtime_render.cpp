// The render side of GameRuntime (web/runtime.h): the render thread that
// draws the latest snapshot for the stream and the one-off pictures, and what
// lab mode draws over it. Split from runtime.cpp, which holds the sim side.
#include "web/runtime.h"

#include <iostream>

#include "engine/imaging/jpeg.h"
#include "engine/render/renderer.h"
#include "engine/render/scene_builder.h"
#include "robots/kinematics.h"
#include "web/scene_input.h"

namespace jenga::web {

namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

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
  return in;
}

void GameRuntime::render_loop() {
  std::unique_ptr<Renderer> renderer;
  try {
    renderer = std::make_unique<Renderer>();
  } catch (const std::exception& e) {
    std::cerr << "jenga serve: renderer unavailable: " << e.what() << "\n";
    end_rendering(std::string("the renderer is unavailable: ") + e.what());
    return;
  }
  JpegEncoder encoder;
  JpegOptions jpeg;
  jpeg.quality = options_.jpeg_quality;
  uint64_t frame_seq = 0;
  uint64_t rendered_state = 0;
  uint64_t rendered_overlay = 0;
  OrbitView rendered_view;
  const auto period = std::chrono::duration<double>(1.0 / options_.stream_fps);
  auto next = Clock::now();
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
        job->done.set_value(renderer->render(build_scene(scene_input(*p, orbit_camera(job->view, job->width, job->height)))));
      } catch (...) {
        job->done.set_exception(std::current_exception());
      }
      frames_.remove_viewer();
      continue;
    }
    if (!frames_.wait_for_viewer(std::chrono::milliseconds(100))) continue;
    std::this_thread::sleep_until(next);
    next += std::chrono::duration_cast<Clock::duration>(period);
    if (next < Clock::now()) next = Clock::now();
    const auto p = published();
    const OrbitView v = view();
    const bool same_view = v.target_W == rendered_view.target_W && v.azimuth == rendered_view.azimuth &&
                           v.elevation == rendered_view.elevation && v.distance == rendered_view.distance;
    // nothing moved and the camera stands still: the last frame is still true
    const uint64_t overlay_seq = overlay_seq_.load();
    if (p->seq == rendered_state && same_view && overlay_seq == rendered_overlay && frames_.latest()) continue;
    try {
      const Camera cam = orbit_camera(v, options_.stream_width, options_.stream_height);
      const FrameView fv = renderer->render_frame(build_scene(scene_input(*p, cam)));
      const std::vector<uint8_t>& bytes = encoder.encode_pixels(fv.rgba, fv.width, fv.height, 4, true, jpeg);
      auto frame = std::make_shared<Frame>();
      frame->seq = ++frame_seq;
      frame->width = fv.width;
      frame->height = fv.height;
      frame->jpeg = bytes;
      frames_.publish(std::move(frame));
      rendered_state = p->seq;
      rendered_overlay = overlay_seq;
      rendered_view = v;
    } catch (const std::exception& e) {
      events_.publish("error", nlohmann::json({{"message", std::string("render: ") + e.what()}}).dump());
    }
  }
  end_rendering("the server is stopping");
}

}  // namespace jenga::web
