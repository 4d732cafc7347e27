#include "game/hints.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "engine/physics/world_state.h"

namespace jenga::game {

const char* to_string(Prediction p) {
  switch (p) {
    case Prediction::kClean: return "clean";
    case Prediction::kTight: return "tight";
    case Prediction::kRisky: return "risky";
    case Prediction::kFalls: return "falls";
    case Prediction::kFailed: return "failed";
  }
  return "failed";
}

Prediction prediction_of(Outcome o) {
  switch (o) {
    case Outcome::kStanding: return Prediction::kClean;
    case Outcome::kTight: return Prediction::kTight;
    case Outcome::kRisky: return Prediction::kRisky;
    case Outcome::kFallen: return Prediction::kFalls;
    case Outcome::kFailed: return Prediction::kFailed;
  }
  return Prediction::kFailed;
}

std::vector<uint32_t> legal_blocks(const Game& game) {
  std::vector<uint32_t> out;
  for (uint32_t id = 0; id < game.world().num_blocks(); ++id)
    if (!game.selection_refusal(id)) out.push_back(id);
  return out;
}

std::optional<uint32_t> lookahead_choice(const Game& game, const std::map<uint32_t, Hint>& hints) {
  std::vector<Game::Candidate> candidates = game.autoplay_candidates();
  if (candidates.empty())
    for (const uint32_t b : legal_blocks(game)) candidates.push_back({b, {}});
  if (candidates.empty()) return std::nullopt;
  auto rank = [](Prediction p) {
    switch (p) {
      case Prediction::kClean: return 0;
      case Prediction::kRisky: return 1;
      case Prediction::kTight: return 2;
      case Prediction::kFailed: return 3;
      case Prediction::kFalls: return 4;
    }
    return 3;
  };
  using Key = std::array<long, 6>;
  auto key = [&](const Game::Candidate& c) {
    const auto it = hints.find(c.block);
    const int cls = it == hints.end() ? 3 : rank(it->second.prediction);
    const long moved = it == hints.end() ? 0 : std::lround(it->second.moved / 0.0005);
    return Key{cls, c.key[0], c.key[1], moved, c.key[2], c.key[3]};
  };
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](const Game::Candidate& a, const Game::Candidate& b) { return key(a) < key(b); });
  return candidates.front().block;
}

namespace {

std::vector<BlockPose> loose_of(const World& world) {
  std::vector<BlockPose> loose;
  for (const BlockPose& b : world.initial_layout())
    if (b.level < 0) loose.push_back(b);
  return loose;
}

// the block is judged once the turn has it out of the tower and lifted: the
// push and the pull are over (each watched for a tower that moves)
bool past_the_pull(Phase p) {
  switch (p) {
    case Phase::kLifting:
    case Phase::kCarrying:
    case Phase::kPlacing:
    case Phase::kReleasing:
    case Phase::kStackerRetreat:
      return true;
    default:
      return false;
  }
}

// the phases whose watch counts: the push, and the pull that follows it
bool watched(Phase p) {
  return p == Phase::kPushing || p == Phase::kPushingOut || p == Phase::kPusherRetract || p == Phase::kPulling;
}

}  // namespace

std::shared_ptr<const ForkSource> fork_source(const Game& game) {
  if (game.busy() || game.moving() || game.building())
    throw std::logic_error("hints: the game must be between turns (a turn, a lab motion or the build is under way)");
  const World& w = game.world();
  // read, not captured: a capture writes the quaternions back and would
  // change the live game by an ulp (a game with hints must replay as one
  // without)
  auto s = std::make_shared<ForkSource>(ForkSource{.scene = w.scene(),
                                                   .tower = w.tower(),
                                                   .loose = loose_of(w),
                                                   .state = w.peek(),
                                                   .fallback = w.guard_fallback(),
                                                   .rules = game.rules(),
                                                   .schedule = game.schedule(),
                                                   .def = game.options().turn,
                                                   .seed = game.next_turn_seed(),
                                                   .pusher = game.spheres(ArmId::kPusher),
                                                   .stacker = game.spheres(ArmId::kStacker),
                                                   .state_hash = w.state_hash(),
                                                   .step = w.step_count(),
                                                   .rest_key = w.rest_key(),
                                                   .world = w.instance()});
  return s;
}

struct HintFork::Impl {
  Impl(const ArmModel& model, std::shared_ptr<const ForkSource> s)
      : source(std::move(s)), world(model, source->scene, source->tower, source->loose) {
    restore_source();
  }
  // the forked state, and the guard's fallback as the live world's
  void restore_source() {
    world.restore(source->state);
    world.set_guard_fallback(source->fallback);
  }
  std::shared_ptr<const ForkSource> source;
  World world;
};

HintFork::HintFork(const ArmModel& model, const Game& game) : HintFork(model, fork_source(game)) {}

HintFork::HintFork(const ArmModel& model, std::shared_ptr<const ForkSource> source)
    : impl_(std::make_unique<Impl>(model, std::move(source))) {}

HintFork::~HintFork() = default;

bool HintFork::adopt(std::shared_ptr<const ForkSource> source) {
  if (!source || source->world == 0 || source->world != impl_->source->world) return false;
  impl_->source = std::move(source);  // (each try restores its state)
  return true;
}

uint64_t HintFork::state_hash() const {
  return impl_->source->state_hash;
}
uint64_t HintFork::step() const {
  return impl_->source->step;
}

TurnResult HintFork::play_block(uint32_t block, double max_seconds) {
  Impl& f = *impl_;
  const ForkSource& src = *f.source;
  f.restore_source();
  TowerRules rules = src.rules;
  ArmSchedule schedule = src.schedule;
  Turn turn(TurnContext{f.world, rules, src.pusher, src.stacker, src.def, &schedule}, TurnStart{block, src.seed, false});
  const auto max_steps = static_cast<uint64_t>(max_seconds / f.world.dt());
  for (uint64_t i = 0; i < max_steps && !turn.done(); ++i) {
    turn.before_step();
    f.world.step();
    turn.after_step();
  }
  TurnResult r = turn.result();
  if (!turn.done()) {
    r.outcome = Outcome::kFailed;
    r.reason = "the turn did not end within " + std::to_string(static_cast<int>(max_seconds)) + " s";
  }
  return r;
}

std::optional<Hint> HintFork::try_block(uint32_t block, const std::function<bool()>& cancelled) {
  Impl& f = *impl_;
  const ForkSource& src = *f.source;
  f.restore_source();
  TowerRules rules = src.rules;
  ArmSchedule schedule = src.schedule;
  Hint h;
  h.block = block;
  if (const auto at = src.rules.slot_of(block)) {
    h.level = at->level;
    h.slot = at->slot;
  }
  const double t0 = f.world.time();
  Turn turn(TurnContext{f.world, rules, src.pusher, src.stacker, src.def, &schedule}, TurnStart{block, src.seed, false});
  auto finish = [&](Prediction p) {
    h.prediction = p;
    const TurnResult& r = turn.result();
    h.peak_force = r.peak_push_force;
    if (!r.reason.empty()) h.reason = r.reason;  // a refusal's words stay
    for (const PhaseWatch& w : r.watch)
      if (watched(w.phase) && w.worst.moved >= h.moved) {
        h.moved = w.worst.moved;
        h.moved_block = w.worst.block;
        h.tilt = std::max(h.tilt, w.worst.tilt);
      }
    h.sim_seconds = f.world.time() - t0;
    return h;
  };
  if (turn.refusal()) {
    h.reason = *turn.refusal();
    return finish(Prediction::kFailed);
  }
  const auto max_steps = static_cast<uint64_t>(kMaxHintSeconds / f.world.dt());
  for (uint64_t i = 0; i < max_steps; ++i) {
    if (cancelled && i % 50 == 0 && cancelled()) return std::nullopt;
    if (turn.done()) break;
    if (past_the_pull(turn.phase())) return finish(Prediction::kClean);
    // tight or risky once the pusher backs out: the pusher's way out is not tried
    if (const auto v = turn.decided()) {
      h.reason = v->reason;
      return finish(prediction_of(v->outcome));
    }
    turn.before_step();
    f.world.step();
    turn.after_step();
  }
  if (!turn.done()) {
    h.reason = "the push was not judged within " + std::to_string(static_cast<int>(kMaxHintSeconds)) + " s";
    return finish(Prediction::kFailed);
  }
  return finish(prediction_of(turn.result().outcome));
}

}  // namespace jenga::game
