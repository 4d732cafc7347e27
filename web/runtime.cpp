#include "web/runtime.h"

#include <chrono>
#include <filesystem>
#include <iostream>

#include "engine/imaging/jpeg.h"
#include "engine/render/renderer.h"
#include "engine/render/scene_builder.h"
#include "robots/kinematics.h"
#include "web/codec.h"
#include "web/scene_input.h"

namespace jenga::web {

namespace {

using Clock = std::chrono::steady_clock;

// the snapshot goes out every this many steps: 30 per simulated second at 2 ms
constexpr int kPublishEvery = 16;
// the sim thread may run this far ahead of the wall clock before it waits
constexpr double kPacingSlack = 0.004;  // s

std::string timestamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

}  // namespace

const nlohmann::json& Published::state_json() const {
  std::call_once(state_once_, [this] {
    state_ = web::state_json(game, snapshot);
    state_["real_time_factor"] = real_time_factor;
    state_["session"] = session_id;
  });
  return state_;
}

GameRuntime::GameRuntime(const ArmModel& model, const SceneDef& scene, const RuntimeOptions& options)
    : model_(model), scene_(scene), options_(options) {
  for (int a = 0; a < kNumArms; ++a)
    spheres_[a] = std::make_unique<planners::ArmSpheres>(planners::build_arm_spheres(model_, scene_.arms[a].tool));
  const planners::ArmSpheres* spheres[kNumArms] = {spheres_[0].get(), spheres_[1].get()};
  plans_ = std::make_unique<PlanJobs>(
      model_, scene_, spheres, [this] { return published()->snapshot; },
      [this](ArmId arm, std::vector<JointVector> waypoints, uint64_t id) { move_arm(arm, std::move(waypoints), id); },
      [this](const nlohmann::json& event) {
        ++overlay_seq_;  // a finished plan may bring its trace into the picture
        events_.publish("plan", event.dump());
      });
  std::filesystem::create_directories(options_.sessions_dir);
  // build the first game here so a bad --levels fails before the server starts
  make_game({options.levels, options.seed, options.mode});
  publish();
}

GameRuntime::~GameRuntime() { stop(); }

void GameRuntime::start() {
  stop_ = false;
  sim_thread_ = std::thread([this] { sim_loop(); });
  plans_->start();
  {
    std::lock_guard lock(render_mutex_);
    rendering_ = true;  // jobs queued before the renderer exists wait for it
  }
  render_thread_ = std::thread([this] { render_loop(); });
}

void GameRuntime::stop() {
  stop_ = true;
  if (plans_) plans_->stop();
  command_cv_.notify_all();
  frames_.close();
  events_.close();
  if (sim_thread_.joinable()) sim_thread_.join();
  if (render_thread_.joinable()) render_thread_.join();
  refuse_queued("the server is shutting down");
}

void GameRuntime::refuse_queued(const std::string& why) {
  std::deque<Command> left;
  {
    std::lock_guard lock(command_mutex_);
    left.swap(commands_);
  }
  for (Command& c : left)
    if (c.pending && c.pending->take()) c.pending->answer.set_value(CommandAnswer::refused({"shutting_down", why}));
}

std::shared_ptr<const Published> GameRuntime::published() const {
  std::lock_guard lock(published_mutex_);
  return published_;
}

std::optional<CommandAnswer> GameRuntime::ask(Command c, std::chrono::milliseconds wait) {
  auto pending = std::make_shared<Pending>();
  std::future<CommandAnswer> answer = pending->answer.get_future();
  c.pending = pending;
  if (stop_) return CommandAnswer::refused({"shutting_down", "the server is shutting down"});
  push_command(std::move(c));
  if (answer.wait_for(wait) == std::future_status::ready) return answer.get();
  // not taken in time: give up, and the sim thread drops it unapplied; if it
  // took it meanwhile, its decision is coming (planning counts iterations)
  if (!pending->take()) return answer.get();
  return std::nullopt;
}

std::optional<CommandAnswer> GameRuntime::select(uint32_t block, std::chrono::milliseconds wait) {
  Command c;
  c.kind = Command::Kind::kSelect;
  c.block = block;
  return ask(std::move(c), wait);
}

void GameRuntime::push_command(Command c) {
  {
    std::lock_guard lock(command_mutex_);
    commands_.push_back(std::move(c));
  }
  command_cv_.notify_all();
}

void GameRuntime::move_arm(ArmId arm, std::vector<JointVector> waypoints, uint64_t plan_id) {
  Command c;
  c.kind = Command::Kind::kMoveArm;
  c.arm = arm;
  c.waypoints = std::move(waypoints);
  c.plan_id = plan_id;
  push_command(std::move(c));
}

std::optional<CommandAnswer> GameRuntime::jog(ArmId arm, const JointVector& target, std::chrono::milliseconds wait) {
  Command c;
  c.kind = Command::Kind::kJog;
  c.arm = arm;
  c.waypoints = {target};
  return ask(std::move(c), wait);
}

LabOverlays GameRuntime::overlays() const {
  std::lock_guard lock(overlay_mutex_);
  return overlays_;
}

void GameRuntime::set_overlays(const LabOverlays& overlays) {
  {
    std::lock_guard lock(overlay_mutex_);
    overlays_ = overlays;
  }
  ++overlay_seq_;
}

ArmScene GameRuntime::arm_scene(ArmId arm, const WorldSnapshot& snap) const {
  return ArmScene(scene_, snap, arm, *spheres_[arm_index(arm)], *spheres_[1 - arm_index(arm)]);
}

CommandAnswer GameRuntime::apply_lab(const Command& c) {
  const char* arm = to_string(c.arm);
  auto refuse = [&](const std::string& code, const std::string& message) {
    // a plan's execution reports through the plan; otherwise whoever watches hears it
    if (!c.pending)
      events_.publish("refused", nlohmann::json({{"arm", arm}, {"code", code}, {"message", message}}).dump());
    if (c.plan_id) plans_->set_execution(c.plan_id, "refused", message);
    return CommandAnswer::refused({code, message});
  };
  std::vector<JointVector> waypoints = c.waypoints;
  if (c.kind == Command::Kind::kJog) {
    // from where the arm is now, checked against the world as it is now
    const JointVector q0 = game_->world().joint_state(c.arm).q;
    const JointVector target = c.waypoints.front();
    if (const auto hit = arm_scene(c.arm, game_->world().snapshot()).segment_collision(q0, target))
      return refuse("collision", std::string("the ") + arm + " would collide: " + *hit);
    waypoints = {q0, target};
  }
  if (const auto refused = game_->move_arm(c.arm, waypoints, c.plan_id ? "plan" : "lab"))
    return refuse(refused->code, refused->message);
  if (c.plan_id) plans_->set_execution(c.plan_id, "started", "");
  events_.publish("move", nlohmann::json({{"arm", arm}, {"waypoints", waypoints.size()}, {"plan", c.plan_id}}).dump());
  CommandAnswer accepted;
  accepted.from = waypoints.front();
  return accepted;
}

CommandAnswer GameRuntime::apply(const Command& c) {
  switch (c.kind) {
    case Command::Kind::kMoveArm:
    case Command::Kind::kJog:
      return apply_lab(c);
    case Command::Kind::kSelect: {
      // queued when a turn is under way (Game::select decides, with the policy the snapshot shows)
      const bool queued = game_->busy();
      if (auto refused = game_->select(c.block)) {
        if (!c.pending)
          events_.publish("refused", nlohmann::json({{"block", c.block}, {"code", refused->code},
                                                     {"message", refused->message}}).dump());
        return CommandAnswer::refused(std::move(*refused));
      }
      CommandAnswer accepted;
      accepted.selection = game::Selection{c.block, queued};
      return accepted;
    }
    case Command::Kind::kNewGame:
      make_game(c.game);
      events_.publish("game", nlohmann::json({{"levels", c.game.levels}, {"seed", c.game.seed},
                                              {"mode", game::to_string(c.game.mode)}}).dump());
      return {};
  }
  return {};
}

std::optional<CommandAnswer> GameRuntime::new_game(const NewGameRequest& request, std::chrono::milliseconds wait) {
  Command c;
  c.kind = Command::Kind::kNewGame;
  c.game = request;
  return ask(std::move(c), wait);
}

OrbitView GameRuntime::view() const {
  std::lock_guard lock(view_mutex_);
  return view_;
}

void GameRuntime::set_view(const OrbitView& view) {
  view.validate();
  std::lock_guard lock(view_mutex_);
  view_ = view;
}

Camera GameRuntime::stream_camera() const {
  return orbit_camera(view(), options_.stream_width, options_.stream_height);
}

std::optional<BoxHit> GameRuntime::pick(double x, double y) const {
  const auto p = published();
  return pick_block(stream_camera(), x, y, p->boxes);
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

void GameRuntime::make_game(const NewGameRequest& r) {
  game::GameOptions o;
  o.levels = r.levels;
  o.seed = r.seed;
  o.mode = r.mode;
  const std::string id = timestamp() + "-" + game::to_string(r.mode) + "-seed" + std::to_string(r.seed) + "-g" +
                         std::to_string(game_id_ + 1) + ".jsonl";
  o.record_path = (std::filesystem::path(options_.sessions_dir) / id).string();
  // the new game first: if it cannot be made, the game under way goes on as it was
  auto next = std::make_unique<game::Game>(model_, scene_, o);
  if (game_) game_->close_session();
  game_ = std::move(next);
  session_id_ = id;
  ++game_id_;
  turns_seen_ = 0;
  last_phase_.clear();
}

void GameRuntime::publish() {
  auto p = std::make_shared<Published>();
  p->seq = ++publish_seq_;
  p->game_id = game_id_;
  p->snapshot = game_->world().snapshot();
  p->game = game_->snapshot(p->snapshot);
  p->real_time_factor = rtf_.load();
  p->session_id = session_id_;
  for (const BlockState& b : p->snapshot.blocks) p->boxes.push_back({b.id.index, b.X_WB, b.size});
  std::lock_guard lock(published_mutex_);
  published_ = std::move(p);
}

void GameRuntime::sim_loop() {
  auto wall0 = Clock::now();
  double sim0 = game_->world().time();
  auto rtf_wall = Clock::now();
  double rtf_sim = sim0;
  int since_publish = 0;
  while (!stop_) {
    // commands at the step boundary
    std::deque<Command> batch;
    {
      std::lock_guard lock(command_mutex_);
      batch.swap(commands_);
    }
    for (const Command& c : batch) {
      // a command whose waiter gave up is dropped: its client was told nothing changed
      if (c.pending && !c.pending->take()) continue;
      CommandAnswer answer;
      try {
        answer = apply(c);
      } catch (const std::exception& e) {
        if (!c.pending) events_.publish("error", nlohmann::json({{"message", e.what()}}).dump());
        answer.refusal = game::CommandRefusal{c.kind == Command::Kind::kNewGame ? "bad_game" : "error", e.what()};
      }
      if (c.kind == Command::Kind::kNewGame && !answer.refusal) {
        wall0 = Clock::now();
        sim0 = game_->world().time();
      }
      // the state the answer speaks of is published before the answer goes out
      publish();
      if (c.pending) c.pending->answer.set_value(std::move(answer));
    }

    if (options_.paused) {
      // the world stands still: only accepted commands change the state
      std::unique_lock lock(command_mutex_);
      command_cv_.wait_for(lock, std::chrono::milliseconds(50),
                           [&] { return stop_.load() || !commands_.empty(); });
      continue;
    }
    if (options_.real_time) {
      // stay in step with the wall clock; sleep (waking for commands) when ahead
      const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
      const double ahead = (game_->world().time() - sim0) - wall;
      if (ahead > kPacingSlack) {
        std::unique_lock lock(command_mutex_);
        command_cv_.wait_for(lock, std::chrono::duration<double>(ahead),
                             [&] { return stop_.load() || !commands_.empty(); });
        continue;
      }
      if (ahead < -0.5) {
        // far behind (the machine is slower than real time): don't try to catch up
        wall0 = Clock::now();
        sim0 = game_->world().time();
      }
    }
    game_->step();

    // turn results and phase changes as events
    for (; turns_seen_ < game_->history().size(); ++turns_seen_)
      events_.publish("turn", turn_json(game_->history()[turns_seen_]).dump());
    // a queued block refused when its turn was to start
    if (const auto refused = game_->take_late_refusal())
      events_.publish("refused", nlohmann::json({{"code", refused->code}, {"message", refused->message}}).dump());
    const auto phase = game_->phase();
    const std::string phase_name = phase ? game::to_string(*phase) : "idle";
    if (phase_name != last_phase_) {
      last_phase_ = phase_name;
      events_.publish("phase", nlohmann::json({{"phase", phase_name}}).dump());
    }
    if (++since_publish >= kPublishEvery) {
      since_publish = 0;
      const auto now = Clock::now();
      const double dw = std::chrono::duration<double>(now - rtf_wall).count();
      if (dw > 1.0) {
        rtf_ = (game_->world().time() - rtf_sim) / dw;
        rtf_wall = now;
        rtf_sim = game_->world().time();
      }
      publish();
    }
  }
  game_->close_session();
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
