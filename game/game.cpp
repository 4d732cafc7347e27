#include "game/game.h"

#include <algorithm>

#include "game/session.h"
#include "game/session_codec.h"
#include "game/skills/camera_perception.h"

namespace jenga::game {

namespace {

TowerDef tower_for(const SceneDef& scene, const GameOptions& o) {
  TowerDef t = scene.tower;
  t.levels = o.mode == Mode::kBuild ? 0 : o.levels;  // build mode: the blocks start on the table
  t.seed = o.seed;
  return t;
}

std::vector<BlockPose> loose_for(const SceneDef& scene, const GameOptions& o) {
  if (o.mode != Mode::kBuild) return {};
  return build_scatter(scene, scene.tower, o.build.blocks, o.seed);
}

// the blocks of the initial layout that stand in the tower
std::vector<BlockPose> tower_blocks(const std::vector<BlockPose>& layout) {
  std::vector<BlockPose> out;
  for (const BlockPose& b : layout)
    if (b.level >= 0) out.push_back(b);
  return out;
}

}  // namespace

const char* to_string(Mode m) {
  switch (m) {
    case Mode::kOnePlayer: return "one-player";
    case Mode::kTwoPlayer: return "two-player";
    case Mode::kAutoplay: return "autoplay";
    case Mode::kBuild: return "build";
  }
  return "unknown";
}

std::optional<Mode> mode_from_string(const std::string& s) {
  for (Mode m : {Mode::kOnePlayer, Mode::kTwoPlayer, Mode::kAutoplay, Mode::kBuild})
    if (s == to_string(m)) return m;
  return std::nullopt;
}

Game::Game(const ArmModel& model, const SceneDef& scene, const GameOptions& options)
    : model_(model),
      options_(options),
      world_(model, scene, tower_for(scene, options), loose_for(scene, options)),
      rules_(world_.tower(), world_.scene(), tower_blocks(world_.initial_layout())),
      pusher_spheres_(planners::build_arm_spheres(model, scene.arms[0].tool)),
      stacker_spheres_(planners::build_arm_spheres(model, scene.arms[1].tool)),
      autoplay_rng_(options.seed ^ 0x5eed5eedULL) {
  if (options.hash_every <= 0) throw std::invalid_argument("hash_every: must be positive");
  ode_seed_ = world_.capture().rand_seed;
  if (options.mode == Mode::kBuild) {
    const TowerDef target = build_tower_def(scene.tower, options.build);
    build_ = std::make_unique<Build>(world_, pusher_spheres_, stacker_spheres_, options.turn, options.build, target,
                                     options.seed * 104729u + 1,
                                     std::make_unique<CameraPerception>(build_vision_config(world_.scene(), target)));
  }
  if (!options.record_path.empty()) {
    try {
      session_ = std::make_unique<SessionWriter>(options.record_path, session_header());
    } catch (const SessionError& e) {
      recording_error_ = std::string(e.what()) + "; the game is not recorded";
    }
  }
  next_motion_step_ = motion_frame_step(0, motion_.format().rate, world_.scene().physics.dt);
}

template <class Write>
void Game::record(Write&& write) {
  if (!session_) return;
  try {
    write(*session_);
  } catch (const SessionError& e) {
    recording_error_ = std::string(e.what()) + "; the recording stopped at step " +
                       std::to_string(world_.step_count()) + " and the game goes on unrecorded";
    session_.reset();
  }
}

void Game::record_motion() {
  if (!session_ || world_.step_count() != next_motion_step_) return;
  const auto chunk = motion_.add(motion_frame(world_.snapshot(), highlighted()));
  ++motion_frames_;
  next_motion_step_ = motion_frame_step(motion_frames_, motion_.format().rate, world_.scene().physics.dt);
  if (chunk) record([&](SessionWriter& w) { w.motion(*chunk); });
}

Game::~Game() = default;

SessionHeader Game::session_header() const {
  SessionHeader h;
  h.build = build_identity();
  h.seed = options_.seed;
  h.ode_seed = ode_seed_;
  h.mode = to_string(options_.mode);
  h.hash_every = options_.hash_every;
  h.tower = tower_def_json(world_.tower());
  h.scene = {{"levels", options_.levels}};
  h.extra["turn"] = options_.turn;
  h.motion = motion_.format();
  if (options_.mode == Mode::kAutoplay && options_.lookahead) h.extra["autoplay"] = "lookahead";
  if (options_.mode == Mode::kBuild)
    h.extra["build"] = {{"blocks", options_.build.blocks},
                        {"autoplay", options_.autoplay_after_build},
                        {"pick_for_carry", options_.build.pick_for_carry}};
  return h;
}

void Game::close_session() {
  if (!session_) return;
  if (const auto chunk = motion_.flush()) record([&](SessionWriter& w) { w.motion(*chunk); });
  record([&](SessionWriter& w) { w.close(world_.step_count()); });
  session_.reset();
}

void Game::record_select(uint32_t block, const std::string& source) {
  record([&](SessionWriter& w) { w.command(world_.step_count(), select_command_json(block, source)); });
}

bool Game::can_queue() const { return turn_ && !next_ && !queued_ && players() == 1 && !over_; }

std::optional<CommandRefusal> Game::take_late_refusal() {
  auto r = std::move(late_refusal_);
  late_refusal_.reset();
  return r;
}

std::optional<CommandRefusal> Game::selection_refusal(uint32_t block) const {
  // a block the world does not have; one the world has but the books do not
  // (build mode: it lies on the table) is not in the tower
  if (block >= world_.num_blocks())
    return CommandRefusal{"unknown_block", describe(game::Refusal::kUnknownBlock, block)};
  game::Refusal why = rules_.legality(block);
  if (why == game::Refusal::kUnknownBlock) why = game::Refusal::kNotInTower;
  if (over_ && !over_reason_.empty()) return CommandRefusal{"game_over", over_reason_ + "; start a new game"};
  if (over_) return CommandRefusal{"tower_fallen", "the tower has fallen: the game is over; start a new game"};
  if (turn_ && !can_queue()) {
    std::string why_busy = "a turn is under way (block " + std::to_string(turn_->result().block) + ")";
    if (next_ || queued_)
      why_busy += " and block " + std::to_string(next_ ? next_->result().block : *queued_) + " is queued next";
    else if (players() == 2)
      why_busy += ": in a two-player game the next player chooses once it is over";
    return CommandRefusal{"busy", why_busy};
  }
  for (ArmId arm : {ArmId::kPusher, ArmId::kStacker})
    if (moving(arm)) return CommandRefusal{"busy", std::string("the ") + jenga::to_string(arm) + " is moving (lab mode)"};
  if (building())
    return CommandRefusal{"busy", "block " + std::to_string(block) + ": the tower is being built (" +
                                      std::to_string(build_->progress().placed) + " of " +
                                      std::to_string(build_->progress().total) + " blocks placed)"};
  if (build_ && !build_->progress().ok)
    return CommandRefusal{"build_failed", "the build failed, there is no tower to play: " + build_->progress().reason};
  if (why != game::Refusal::kNone) return CommandRefusal{"illegal", describe(why, block)};
  switch (set_aside(block)) {
    case SetAside::kTight:
      return CommandRefusal{"tight", "block " + std::to_string(block) + " is tight: it resisted the push; choose another"};
    case SetAside::kRisky:
      return CommandRefusal{"risky", "block " + std::to_string(block) +
                                         " is risky: pushing it moved the tower, and the pusher backed off; choose another"};
    case SetAside::kUntakeable:
      return CommandRefusal{"cannot_take", "block " + std::to_string(block) +
                                               ": the stacker could not take it once pushed out (until the tower changes)"};
    case SetAside::kNone:
      break;
  }
  return std::nullopt;
}

std::optional<CommandRefusal> Game::select(uint32_t block, const std::string& source) {
  if (auto refused = selection_refusal(block)) return refused;
  if (turn_) {
    // queued: recorded now, started when the turn under way lets the pusher go
    record_select(block, source);
    queued_ = block;
    start_queued();
    return std::nullopt;
  }
  // the turn plans the take before anything moves: a block the stacker could
  // not take is refused, and the game is as it was (nothing recorded)
  return start_turn(block, false, &source);
}

std::optional<CommandRefusal> Game::start_turn(uint32_t block, bool queued, const std::string* record_source) {
  const uint64_t turn_seed = next_turn_seed();
  auto turn = std::make_unique<Turn>(
      TurnContext{world_, rules_, pusher_spheres_, stacker_spheres_, options_.turn, &schedule_},
      TurnStart{block, turn_seed, queued});
  if (turn->refusal()) {
    untakeable_.insert(block);
    CommandRefusal refused{"cannot_take", *turn->refusal()};
    end_if_nothing_left();
    return refused;
  }
  if (record_source) record_select(block, *record_source);
  ++turns_started_;
  if (queued) {
    turn_->release_pusher();
    next_ = std::move(turn);
    if (next_->done()) end_turn(next_);
  } else {
    turn_ = std::move(turn);
    if (turn_->done()) end_turn(turn_);  // failed at once (e.g. no path to the block)
  }
  return std::nullopt;
}

void Game::start_queued() {
  if (!queued_ || next_ || over_ || (turn_ && !turn_->takes_queued_push())) return;
  const uint32_t block = *queued_;
  queued_.reset();
  // the tower may have changed since the block was chosen
  std::optional<CommandRefusal> refused;
  const game::Refusal why = rules_.legality(block);
  if (why != game::Refusal::kNone) refused = CommandRefusal{"illegal", describe(why, block)};
  else refused = start_turn(block, turn_ != nullptr);
  if (refused) late_refusal_ = refused;
}

std::optional<CommandRefusal> Game::lab_refusal() const {
  if (turn_)
    return CommandRefusal{"busy", "a turn is under way (block " + std::to_string(turn_->result().block) +
                                      "): the arms are the game's until it ends"};
  if (building()) return CommandRefusal{"busy", "the tower is being built: the arms are the build's until it ends"};
  return std::nullopt;
}

std::optional<CommandRefusal> Game::move_arm(ArmId arm, const std::vector<JointVector>& waypoints,
                                             const std::string& source) {
  if (auto refused = lab_refusal()) return refused;
  if (const auto why = check_move(model_, world_.joint_state(arm).q, waypoints)) return CommandRefusal{"bad_move", *why};
  record([&](SessionWriter& w) { w.command(world_.step_count(), move_arm_command_json(arm, waypoints, source)); });
  planners::TimingOptions timing;
  timing.velocity_scale = options_.turn.velocity_scale;
  timing.acceleration_scale = options_.turn.acceleration_scale;
  motions_[arm_index(arm)].emplace(model_, arm, waypoints, timing, world_.time());
  return std::nullopt;
}

std::vector<Game::Candidate> Game::ranked_candidates(std::mt19937_64* rng) const {
  // the robots' strategy, as a careful player's: every legal block not known
  // to be tight, ranked by (1) not leaving a level on one edge block (the
  // levels above would rest on one side), (2) depth: a block at least four
  // levels under the highest complete one (the levels right above a light top
  // are dragged by the push) and above the bottom three, (3) the middle block (pushing an edge block
  // tips the level above), (4) the push direction the pusher already faces
  // (even and odd levels are pushed along different axes: turning the stick
  // round costs a long move), then seeded random
  const int top = rules_.highest_complete_level();
  const auto pusher_axis = [&](uint32_t id) { return rules_.slot_of(id)->level % 2; };
  std::vector<uint32_t> legal;
  for (uint32_t id : rules_.legal_blocks())
    if (set_aside(id) == SetAside::kNone) legal.push_back(id);
  if (rng) std::shuffle(legal.begin(), legal.end(), *rng);
  std::vector<Candidate> ranked;
  for (uint32_t id : legal) {
    const LevelSlot at = *rules_.slot_of(id);
    std::vector<int> others;  // the slots still filled beside it
    for (int slot = 0; slot < kBlocksPerLevel; ++slot)
      if (slot != at.slot && rules_.block_at({at.level, slot})) others.push_back(slot);
    const bool lone_edge = others.size() == 1 && others[0] != 1;
    // the bottom three levels come last: there the cup must come down beside
    // the pedestal and the stacker's straight lines often do not work out
    const int depth = at.level > top - 4 ? 2 : at.level < 3 ? 1 : 0;
    ranked.push_back({id,
                      {lone_edge ? 1 : 0, depth, at.slot == 1 ? 0 : 1,
                       last_pushed_level_ && pusher_axis(id) != *last_pushed_level_ % 2 ? 1 : 0}});
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const Candidate& a, const Candidate& b) { return a.key < b.key; });
  return ranked;
}

std::optional<uint32_t> Game::autoplay_choice() {
  const std::vector<Candidate> ranked = ranked_candidates(&autoplay_rng_);
  if (ranked.empty()) return std::nullopt;
  return ranked.front().block;
}

std::vector<Game::Candidate> Game::autoplay_candidates() const {
  return ranked_candidates(nullptr);
}

std::optional<uint32_t> Game::block_in_play() const {
  if (!turn_) return std::nullopt;
  return turn_->result().block;
}

std::vector<uint32_t> Game::highlighted() const {
  std::vector<uint32_t> out;
  if (turn_) out.push_back(turn_->result().block);
  if (next_) out.push_back(next_->result().block);
  else if (queued_) out.push_back(*queued_);
  return out;
}

void Game::end_turn(std::unique_ptr<Turn>& turn) {
  const TurnResult r = turn->result();
  turn.reset();
  last_pushed_level_ = r.from.level;  // the pusher waits at that level's end face
  auto history = std::make_shared<std::vector<TurnResult>>(*history_);
  history->push_back(r);
  history_ = std::move(history);
  switch (r.outcome) {
    case Outcome::kStanding:
      ++score_[player_];
      untakeable_.clear();  // the next slot is another: the stacker may take them now
      if (players() == 2) player_ = 1 - player_;
      break;
    case Outcome::kTight:
      tight_.insert(r.block);  // same player chooses again
      break;
    case Outcome::kRisky:
      risky_.insert(r.block);  // same player chooses again
      break;
    case Outcome::kFallen:
      over_ = true;
      loser_ = player_;
      queued_.reset();
      break;
    case Outcome::kFailed:
      // the robots get a real attempt at every turn; when several in a row
      // fail, they cannot go on, and the game says so rather than failing every turn
      if (++failed_in_row_ >= kMaxFailedInRow) {
        over_ = true;
        queued_.reset();
        over_reason_ = "the robots cannot go on: " + std::to_string(failed_in_row_) +
                       " turns in a row failed (the last: " + r.reason + ")";
      }
      break;
  }
  if (r.outcome != Outcome::kFailed) failed_in_row_ = 0;
  record([&](SessionWriter& w) { w.turn(world_.step_count(), turn_result_json(r)); });
  // the other turn under way ends with the game; else a queued push takes
  // over as the turn under way, with both arms once the stacker is free
  for (std::unique_ptr<Turn>* t : {&turn_, &next_}) {
    if (!*t || !over_) continue;
    (*t)->abort(over_reason_.empty() ? "the tower fell in the turn of block " + std::to_string(r.block) +
                                           " before this turn was done"
                                     : over_reason_);
    end_turn(*t);
  }
  if (!turn_ && next_) {
    turn_ = std::move(next_);
    turn_->acquire_stacker();
    turn_->set_push_held(false);
  }
  end_if_nothing_left();
}

bool Game::autoplays() const {
  return (options_.mode == Mode::kAutoplay && !options_.lookahead) ||
         (options_.mode == Mode::kBuild && options_.autoplay_after_build);
}

std::optional<BuildProgress> Game::build_progress() const {
  if (!build_) return std::nullopt;
  return build_->progress();
}

void Game::end_build() {
  const BuildProgress& p = build_->progress();
  if (p.ok) {
    // the game goes on on the tower as built: each block where physics has it
    rules_ = TowerRules(build_tower_def(world_.scene().tower, options_.build), world_.scene(), build_->built_layout());
  }
  record([&](SessionWriter& w) { w.turn(world_.step_count(), build_result_json(p)); });
}

void Game::step() {
  if (building()) {
    build_->before_step();
    world_.step();
    build_->after_step();
    if (build_->done()) end_build();
    if (world_.step_count() % static_cast<uint64_t>(options_.hash_every) == 0)
      record([&](SessionWriter& w) { w.hash(world_.step_count(), world_.state_hash()); });
    record_motion();
    return;
  }
  if (autoplays() && !turn_ && !over_ && !(build_ && !build_->progress().ok)) {
    // a failed turn leaves the block in play: don't choose it again at once
    if (!history_->empty() && history_->back().outcome == Outcome::kFailed) tight_.insert(history_->back().block);
    // a refused choice (the stacker could not take it) is not chosen again
    // until the tower changes: choose another, until one starts or none is left
    // (any other refusal, e.g. a lab motion under way, waits for the next step)
    while (!turn_ && !over_) {
      const auto choice = autoplay_choice();
      if (!choice) break;
      const auto refused = select(*choice, "autoplay");
      if (!refused || refused->code != "cannot_take") break;
    }
    // (a failed turn's block just set aside may have been the last)
    if (!turn_) end_if_nothing_left();
  }
  // autoplay queues its next push once the block in play is in the cup
  if (autoplays() && options_.turn.autoplay_queue && turn_ && can_queue() && turn_->takes_queued_push()) {
    while (can_queue() && !next_) {
      const auto choice = autoplay_choice();
      if (!choice || select(*choice, "autoplay")) break;
      if (take_late_refusal()) continue;  // the stacker could not take it: another
    }
  }
  start_queued();
  // with a queued push under way the stacker goes from one block to the next
  if (turn_ && next_) turn_->want_stacker();
  for (const auto& m : motions_)
    if (m) m->before_step(world_);
  if (turn_) turn_->before_step();
  if (next_) next_->before_step();
  world_.step();
  for (auto& m : motions_)
    if (m && m->done(world_)) m.reset();
  if (turn_) turn_->after_step();
  // a queued push touches the tower once the turn before is over
  if (next_) {
    next_->set_push_held(turn_ != nullptr);
    next_->after_step();
  }
  if (turn_ && turn_->done()) end_turn(turn_);
  if (next_ && next_->done()) end_turn(next_);
  if (world_.step_count() % static_cast<uint64_t>(options_.hash_every) == 0)
    record([&](SessionWriter& w) { w.hash(world_.step_count(), world_.state_hash()); });
  record_motion();
}

Game::SetAside Game::set_aside(uint32_t block) const {
  if (tight_.count(block)) return SetAside::kTight;
  if (risky_.count(block)) return SetAside::kRisky;
  if (untakeable_.count(block)) return SetAside::kUntakeable;
  return SetAside::kNone;
}

void Game::end_if_nothing_left() {
  if (over_ || turn_ || next_ || queued_ || building() || (build_ && !build_->progress().ok)) return;
  const std::vector<uint32_t> legal = rules_.legal_blocks();
  int tight = 0, risky = 0, untakeable = 0;
  for (const uint32_t id : legal) {
    switch (set_aside(id)) {
      case SetAside::kTight: ++tight; break;
      case SetAside::kRisky: ++risky; break;
      case SetAside::kUntakeable: ++untakeable; break;
      case SetAside::kNone: return;  // a block a turn can start from
    }
  }
  over_ = true;
  queued_.reset();
  over_reason_ = legal.empty() ? "the robots cannot go on: no legal block is left"
                               : "the robots cannot go on: of the " + std::to_string(legal.size()) +
                                     " legal blocks, " + std::to_string(tight) + " were tight, " +
                                     std::to_string(risky) + " moved the tower (risky) and the stacker cannot take " +
                                     std::to_string(untakeable);
}

void Game::run_turn(uint64_t max_steps) {
  for (uint64_t i = 0; i < max_steps && turn_; ++i) step();
}

ArmActivity Game::activity(ArmId arm) const {
  if (next_ && next_->owns(arm)) return next_->activity(arm);
  if (turn_) return turn_->activity(arm);
  ArmActivity a;
  if (moving(arm)) a.phase = "moving";
  if (building() && arm == ArmId::kStacker) a.phase = to_string(build_->phase());
  a.force = world_.tool_force(arm).norm();
  return a;
}

std::optional<Phase> Game::phase() const {
  if (!turn_) return std::nullopt;
  return turn_->phase();
}

GameSnapshot Game::snapshot(const WorldSnapshot& snap) const {
  GameSnapshot g;
  g.step = snap.step;
  g.time = snap.time;
  g.state_hash = snap.state_hash;
  g.mode = options_.mode;
  g.levels = options_.levels;
  g.seed = options_.seed;
  size_t n = 0;
  for (const BlockState& b : snap.blocks) n = std::max<size_t>(n, b.id.index + 1);
  g.blocks.resize(n);
  // (an id without a block is the policy's unknown block)
  for (uint32_t id = 0; id < n; ++id) {
    g.blocks[id].id = id;
    g.blocks[id].refusal = CommandRefusal{"unknown_block", describe(game::Refusal::kUnknownBlock, id)};
  }
  for (const BlockState& b : snap.blocks) {
    BlockView& v = g.blocks[b.id.index];
    v.slot = rules_.slot_of(b.id.index);
    v.refusal = selection_refusal(b.id.index);
    v.tight = tight_.count(b.id.index) > 0;
    v.risky = risky_.count(b.id.index) > 0;
  }
  const auto view = [&](const Turn& t) {
    return TurnView{t.result().block, t.phase(), t.result().start_time, snap.time - t.result().start_time};
  };
  if (turn_) g.turn = view(*turn_);
  if (next_) g.next = view(*next_);
  else if (queued_) g.next = TurnView{*queued_, std::nullopt, 0.0, 0.0};
  g.can_queue = can_queue();
  for (ArmId arm : {ArmId::kPusher, ArmId::kStacker}) {
    g.arms[arm_index(arm)] = activity(arm);
    g.lab_moving[arm_index(arm)] = moving(arm);
  }
  g.building = building();
  g.players = players();
  g.current_player = player_;
  g.score = {score_[0], score_[1]};
  g.over = over_;
  g.over_reason = over_reason_;
  g.loser = loser_;
  g.top_level = rules_.top_level();
  g.highest_complete_level = rules_.highest_complete_level();
  g.build = build_progress();
  g.history = history_;
  return g;
}

}  // namespace jenga::game
