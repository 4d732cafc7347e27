#include "game/hints.h"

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

std::vector<uint32_t> legal_blocks(const Game& game) {
  std::vector<uint32_t> out;
  for (uint32_t id = 0; id < game.world().num_blocks(); ++id)
    if (!game.selection_refusal(id)) out.push_back(id);
  return out;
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

struct HintFork::Impl {
  Impl(const ArmModel& model, const Game& game)
      : world(model, game.world().scene(), game.world().tower(), loose_of(game.world())),
        rules(game.rules()),
        schedule(game.schedule()),
        def(game.options().turn),
        seed(game.next_turn_seed()),
        pusher(game.spheres(ArmId::kPusher)),
        stacker(game.spheres(ArmId::kStacker)) {}
  World world;
  WorldState state;  // the live state, restored before each try
  const TowerRules rules;
  const ArmSchedule schedule;
  const TurnDef def;
  const uint64_t seed;
  const planners::ArmSpheres& pusher;
  const planners::ArmSpheres& stacker;
};

HintFork::HintFork(const ArmModel& model, const Game& game) {
  if (game.busy() || game.moving() || game.building())
    throw std::logic_error("hints: the game must be between turns (a turn, a lab motion or the build is under way)");
  impl_ = std::make_unique<Impl>(model, game);
  // read, not captured: a capture writes the quaternions back and would
  // change the live game by an ulp (a game with hints must replay as one
  // without)
  impl_->state = game.world().peek();
  impl_->world.restore(impl_->state);
  state_hash_ = game.world().state_hash();
  step_ = game.world().step_count();
}

HintFork::~HintFork() = default;

std::optional<Hint> HintFork::try_block(uint32_t block, const std::function<bool()>& cancelled) {
  Impl& f = *impl_;
  f.world.restore(f.state);
  TowerRules rules = f.rules;
  ArmSchedule schedule = f.schedule;
  Hint h;
  h.block = block;
  const double t0 = f.world.time();
  Turn turn(TurnContext{f.world, rules, f.pusher, f.stacker, f.def, &schedule}, TurnStart{block, f.seed, false});
  auto finish = [&](Prediction p) {
    h.prediction = p;
    const TurnResult& r = turn.result();
    h.peak_force = r.peak_push_force;
    h.reason = r.reason;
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
    turn.before_step();
    f.world.step();
    turn.after_step();
  }
  if (!turn.done()) {
    h.reason = "the push was not judged within " + std::to_string(static_cast<int>(kMaxHintSeconds)) + " s";
    return finish(Prediction::kFailed);
  }
  switch (turn.result().outcome) {
    case Outcome::kTight: return finish(Prediction::kTight);
    case Outcome::kRisky: return finish(Prediction::kRisky);
    case Outcome::kFallen: return finish(Prediction::kFalls);
    case Outcome::kStanding: return finish(Prediction::kClean);
    case Outcome::kFailed: break;
  }
  return finish(Prediction::kFailed);
}

}  // namespace jenga::game
