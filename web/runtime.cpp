#include "web/runtime.h"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>

#include "web/codec.h"

namespace jenga::web {

namespace {

using Clock = std::chrono::steady_clock;

// the snapshot goes out every this many steps: 30 per simulated second at 2 ms
constexpr int kPublishEvery = 16;
// the sim thread may run this far ahead of the wall clock before it waits
constexpr double kPacingSlack = 0.004;  // s
// the hints start once the world's state hash has held this many steps (the
// tower at rest: after a turn it changes for some hundred steps as it settles)
constexpr int kHintRestSteps = 25;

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
    state_["recording"] = recording_error.empty() ? nlohmann::json{{"on", true}}
                                                  : nlohmann::json{{"on", false}, {"error", recording_error}};
    state_["state_hash"] = game::hash_to_hex(state_hash);
    state_["rest_key"] = game::hash_to_hex(rest_key);
    std::string why;
    nlohmann::json h = {{"on", hints_on}, {"status", hints_status(&why)}, {"lookahead", lookahead}};
    if (!why.empty()) h["why"] = why;
    if (hints) {
      h["tried"] = hints->hints.size();
      h["total"] = hints->blocks.size();
    }
    state_["hints"] = h;
  });
  return state_;
}

std::string Published::hints_status(std::string* why) const {
  auto say = [why](const char* words) {
    if (why) *why = words;
  };
  if (!hints_on) return "off";
  if (hints) return hints->done ? "ready" : "computing";
  if (game.over) say("the game is over");
  else if (game.turn) say("a turn is under way: the hints come when the tower is at rest again");
  else if (game.building) say("the tower is being built");
  else say("the tower is coming to rest");
  return "waiting";
}

GameRuntime::GameRuntime(const ArmModel& model, const SceneDef& scene, const RuntimeOptions& options)
    : model_(model), scene_(scene), options_(options), viewers_(options.max_viewers, options.viewer_epoch) {
  presence_.touch();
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
  // a folder that cannot be made is not fatal: the games go on unrecorded,
  // and the state, the log and the page say why (the game's recording_error)
  std::error_code dir_error;
  std::filesystem::create_directories(options_.sessions_dir, dir_error);
  // build the first game here so a bad --levels fails before the server starts
  make_game({options.levels, options.seed, options.mode, options.lookahead});
  publish();
}

GameRuntime::~GameRuntime() { stop(); }

void GameRuntime::start() {
  stop_ = false;
  {
    std::lock_guard lock(command_mutex_);
    commands_closed_ = false;
  }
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
  if (hint_worker_) hint_worker_->cancel();  // the sim thread made it: read once it has ended
  if (render_thread_.joinable()) render_thread_.join();
  refuse_queued("the server is shutting down");
}

void GameRuntime::refuse_queued(const std::string& why) {
  std::deque<Command> left;
  {
    std::lock_guard lock(command_mutex_);
    commands_closed_ = true;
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
  if (wait < std::chrono::milliseconds::zero()) wait = options_.decision_wait;
  auto pending = std::make_shared<Pending>();
  std::future<CommandAnswer> answer = pending->answer.get_future();
  c.pending = pending;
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
    if (commands_closed_) {
      // the sim thread is gone: answered now, never queued
      if (c.pending && c.pending->take())
        c.pending->answer.set_value(CommandAnswer::refused({"shutting_down", "the server is shutting down"}));
      return;
    }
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
  // the arms are the game's during a turn: that first, before any collision
  if (const auto busy = game_->lab_refusal()) return refuse(busy->code, busy->message);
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
      auto refused = game_->select(c.block);
      // a block queued behind a turn that is already carrying starts at once,
      // and the stacker may not be able to take it: then that is the answer
      if (!refused && queued) refused = game_->take_late_refusal();
      if (refused) {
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
  return picture_camera(view(), options_.stream_width, options_.stream_height);
}

OrbitView GameRuntime::view_of(const std::string& viewer) const {
  if (viewer.empty()) return view();
  const auto own = viewers_.view_of(viewer);
  return own ? *own : view();
}

Camera GameRuntime::viewer_camera(const std::string& viewer) const {
  const auto info = viewer.empty() ? std::nullopt : viewers_.info(viewer);
  if (!info || info->width == 0) return picture_camera(view_of(viewer), options_.stream_width, options_.stream_height);
  return picture_camera(view_of(viewer), info->width, info->height);
}

Camera GameRuntime::viewer_camera(const std::string& viewer, StreamSize shown) const {
  return picture_camera(view_of(viewer), shown.width, shown.height);
}

namespace {
int64_t steady_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now().time_since_epoch()).count();
}
}  // namespace

void Presence::touch() { last_used_ms.store(steady_ms()); }

double Presence::idle_seconds() const { return (steady_ms() - last_used_ms.load()) / 1000.0; }

std::optional<BoxHit> GameRuntime::pick(double x, double y) const { return pick(*published(), x, y); }

std::optional<BoxHit> GameRuntime::pick(const Published& p, double x, double y) const {
  return pick_block(stream_camera(), x, y, p.boxes);
}

void GameRuntime::make_game(const NewGameRequest& r) {
  game::GameOptions o;
  o.levels = r.levels;
  o.seed = r.seed;
  o.mode = r.mode;
  o.lookahead = r.lookahead && r.mode == game::Mode::kAutoplay;
  const std::string tag = options_.session_tag.empty() ? "" : options_.session_tag + "-";
  const std::string stem = timestamp() + "-" + tag + game::to_string(r.mode) + "-seed" + std::to_string(r.seed) +
                           "-g" + std::to_string(game_id_ + 1);
  // never over an earlier recording (a server restarted within the same
  // second names its first game as the last one's)
  std::string id = stem + ".jsonl";
  std::error_code ec;
  for (int n = 2; std::filesystem::exists(std::filesystem::path(options_.sessions_dir) / id, ec); ++n)
    id = stem + "-" + std::to_string(n) + ".jsonl";
  o.record_path = (std::filesystem::path(options_.sessions_dir) / id).string();
  // the new game first: if it cannot be made, the game under way goes on as it was
  auto next = std::make_unique<game::Game>(model_, scene_, o);
  if (game_) game_->close_session();
  game_ = std::move(next);
  session_id_ = id;
  ++game_id_;
  turns_seen_ = 0;
  last_phase_.clear();
  // the hints of the game before are of another game
  if (hint_worker_) hint_worker_->cancel();
  hint_run_ = 0;
  hint_rest_steps_ = 0;
  lookahead_ = o.lookahead;
  if (o.lookahead) hints_on_ = true;
  if (r.mode == game::Mode::kTwoPlayer) hints_on_ = false;  // off by default: they would be a cheat
}

bool GameRuntime::set_hints(bool on) {
  if (!on && lookahead_) return false;
  hints_on_ = on;
  ++overlay_seq_;  // the picture's colours change
  return true;
}

bool GameRuntime::hints_idle() const {
  return !game_->busy() && !game_->moving() && !game_->building() && !game_->over();
}

void GameRuntime::update_hints() {
  const bool wanted = hints_on_.load() || lookahead_.load();
  if (!wanted || !hints_idle()) {
    if (hint_run_) hint_worker_->cancel();
    hint_run_ = 0;
    hint_rest_steps_ = 0;
    return;
  }
  const uint64_t key = game_->world().rest_key();
  if (key != hint_seen_key_) {
    // the tower moved: hints for the state before are for another state
    hint_seen_key_ = key;
    hint_rest_steps_ = 0;
    if (hint_run_ && key != hint_run_key_) {
      hint_worker_->cancel();
      hint_run_ = 0;
    }
    return;
  }
  if (hint_run_) {
    // the look-ahead opponent chooses once its hints are all in
    const auto set = hint_worker_->latest();
    if (!lookahead_ || !set || set->run != hint_run_ || !set->done || game_->busy()) return;
    if (lookahead_chose_ == hint_run_) return;  // tried these hints already (every choice was refused)
    lookahead_chose_ = hint_run_;
    std::map<uint32_t, game::Hint> hints = set->hints;
    while (const auto choice = game::lookahead_choice(*game_, hints)) {
      const auto refused = game_->select(*choice, "lookahead");
      if (!refused) return;
      events_.publish("refused", nlohmann::json({{"block", *choice}, {"code", refused->code},
                                                 {"message", refused->message}, {"source", "lookahead"}}).dump());
      hints.erase(*choice);
      if (refused->code != "cannot_take") break;
    }
    // nothing could start from these hints: the next run (the state
    // changes) tries again, rather than the same refusals every step
    return;
  }
  if (++hint_rest_steps_ < kHintRestSteps) return;
  if (!hint_worker_) {
    game::HintWorkerOptions wo;
    wo.threads = options_.hint_threads;
    wo.low_priority = options_.hint_low_priority;
    hint_worker_ = std::make_unique<game::HintWorker>(model_, wo);
    hint_worker_->set_listener([this](const std::shared_ptr<const game::HintSet>& set) {
      if (set->run != hint_run_.load()) return;  // a run cancelled meanwhile
      events_.publish("hints", nlohmann::json({{"state_hash", game::hash_to_hex(set->state_hash)},
                                               {"rest_key", game::hash_to_hex(set->rest_key)},
                                               {"tried", set->hints.size()},
                                               {"total", set->blocks.size()},
                                               {"done", set->done}}).dump());
    });
  }
  hint_run_key_ = key;
  hint_run_ = hint_worker_->start(game::fork_source(*game_), game::legal_blocks(*game_));
}

void GameRuntime::publish() {
  auto p = std::make_shared<Published>();
  p->seq = ++publish_seq_;
  p->game_id = game_id_;
  p->snapshot = game_->world().snapshot();
  p->game = game_->snapshot(p->snapshot);
  p->real_time_factor = rtf_.load();
  p->session_id = session_id_;
  p->recording_error = game_->recording_error();
  if (p->recording_error != logged_recording_error_) {
    logged_recording_error_ = p->recording_error;
    if (!p->recording_error.empty()) {
      std::cerr << "jenga serve: " << (options_.session_tag.empty() ? "" : "room " + options_.session_tag + ": ")
                << p->recording_error << std::endl;
      events_.publish("error", nlohmann::json({{"message", p->recording_error}, {"code", "not_recorded"}}).dump());
    }
  }
  for (const BlockState& b : p->snapshot.blocks) p->boxes.push_back({b.id.index, b.X_WB, b.size});
  p->state_hash = game_->world().state_hash();
  p->rest_key = game_->world().rest_key();
  p->hints_on = hints_on_.load() || lookahead_.load();
  p->lookahead = lookahead_.load();
  if (hint_worker_ && hint_run_ && hints_idle()) {
    // only the hints of exactly this state
    auto set = hint_worker_->latest();
    if (set && set->run == hint_run_.load() && set->rest_key == p->rest_key) p->hints = std::move(set);
  }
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
    // the whole batch is claimed at the boundary: a waiter's bound is on the
    // sim thread reaching it, not on the commands ahead of its own; a command
    // whose waiter gave up first is dropped (its client was told nothing changed)
    std::erase_if(batch, [](const Command& c) { return c.pending && !c.pending->take(); });
    for (const Command& c : batch) {
      CommandAnswer answer;
      try {
        answer = apply(c);
      } catch (const std::exception& e) {
        if (!c.pending) events_.publish("error", nlohmann::json({{"message", e.what()}}).dump());
        answer = CommandAnswer::refused({c.kind == Command::Kind::kNewGame ? "bad_game" : "internal", e.what()});
      }
      if (c.kind == Command::Kind::kNewGame && !answer.refusal) {
        wall0 = Clock::now();
        sim0 = game_->world().time();
      }
      // the state the answer speaks of is published before the answer goes out
      // (and the answer goes out whatever happens)
      try {
        publish();
      } catch (const std::exception& e) {
        events_.publish("error", nlohmann::json({{"message", std::string("publish: ") + e.what()}}).dump());
      }
      if (c.pending) c.pending->answer.set_value(std::move(answer));
    }

    if (options_.paused) {
      // the world stands still: only accepted commands change the state
      std::unique_lock lock(command_mutex_);
      command_cv_.wait_for(lock, std::chrono::milliseconds(50),
                           [&] { return stop_.load() || !commands_.empty(); });
      lock.unlock();
      update_hints();
      // the hints that came meanwhile go out (a paused world publishes on commands only)
      if (hint_worker_ && hint_run_ && hint_worker_->latest() != published()->hints && hints_idle()) publish();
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
    update_hints();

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

}  // namespace jenga::web
