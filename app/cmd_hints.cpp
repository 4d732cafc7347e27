// jenga hints: what the push of each legal block would do, tried in forks of
// the physics (game/hints.h), as JSON; with --check, each block is then also
// played for real (a fresh game brought to the same state) and compared.
#include <chrono>
#include <iostream>
#include <map>
#include <memory>

#include "app/command.h"
#include "game/hints.h"
#include "game/session.h"
#include "robots/model_io.h"

namespace jenga::app {

namespace {

struct HintsArgs {
  int levels = 18;
  uint64_t seed = 1;
  std::vector<uint32_t> after;   // blocks played first, in order
  std::vector<uint32_t> blocks;  // the blocks to try (default: every legal one)
  double max_turn_seconds = 120.0;
  bool check = false;
};

// the real turn's outcome in the predictions' words
const char* as_prediction(game::Outcome o) {
  switch (o) {
    case game::Outcome::kStanding: return "clean";
    case game::Outcome::kTight: return "tight";
    case game::Outcome::kRisky: return "risky";
    case game::Outcome::kFallen: return "falls";
    case game::Outcome::kFailed: return "failed";
  }
  return "failed";
}

// a one-player game with `after` played, turn by turn; BadInput for a block
// the game refuses
std::unique_ptr<game::Game> brought_to(const HintsArgs& a) {
  game::GameOptions o;
  o.levels = a.levels;
  o.seed = a.seed;
  std::unique_ptr<game::Game> g;
  try {
    g = std::make_unique<game::Game>(default_arm_model(), default_scene_def(), o);
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  }
  const auto max_steps = static_cast<uint64_t>(a.max_turn_seconds / g->world().dt());
  for (const uint32_t b : a.after) {
    if (const auto refused = g->select(b)) throw BadInput("--after-blocks: block " + std::to_string(b) + ": " + refused->message);
    g->run_turn(max_steps);
    if (g->over()) throw BadInput("--after-blocks: the game is over after block " + std::to_string(b));
  }
  return g;
}

std::function<int()> setup_hints(CLI::App& cmd) {
  auto a = std::make_shared<HintsArgs>();
  cmd.add_option("--levels", a->levels, "tower levels")->capture_default_str()->check(CLI::Range(3, 40));
  cmd.add_option("--seed", a->seed, "seed of the tower tolerances and planners")->capture_default_str();
  cmd.add_option("--after-blocks", a->after, "blocks played first, in order (comma separated)")->delimiter(',');
  cmd.add_option("--blocks", a->blocks, "the blocks to try (default: every legal one)")->delimiter(',');
  cmd.add_flag("--check", a->check, "play every tried block for real too, and compare (slow: a turn each)");
  return [a] {
    const auto wall0 = std::chrono::steady_clock::now();
    std::unique_ptr<game::Game> g = brought_to(*a);
    std::vector<uint32_t> blocks = a->blocks.empty() ? game::legal_blocks(*g) : a->blocks;
    for (const uint32_t b : blocks)
      if (const auto why = g->selection_refusal(b)) throw BadInput("--blocks: block " + std::to_string(b) + ": " + why->message);
    game::HintFork fork(default_arm_model(), *g);
    nlohmann::json hints = nlohmann::json::array();
    std::map<std::string, std::map<std::string, int>> confusion;  // predicted -> actual -> count
    int matched = 0;
    double fork_wall = 0;
    for (const uint32_t b : blocks) {
      const auto t0 = std::chrono::steady_clock::now();
      const game::Hint h = *fork.try_block(b);
      fork_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto from = g->rules().slot_of(b);
      nlohmann::json j = {{"block", b},
                          {"level", from ? from->level : -1},
                          {"slot", from ? from->slot : -1},
                          {"prediction", game::to_string(h.prediction)},
                          {"peak_force", h.peak_force},
                          {"moved", h.moved},
                          {"tilt", h.tilt},
                          {"moved_block", h.moved_block},
                          {"sim_seconds", h.sim_seconds},
                          {"reason", h.reason}};
      if (a->check) {
        // the real turn, from the same state in a game of its own
        std::unique_ptr<game::Game> real = brought_to(*a);
        std::string actual = "failed";
        if (const auto refused = real->select(b)) {
          actual = refused->code == "cannot_take" ? "failed" : refused->code;
        } else {
          real->run_turn(static_cast<uint64_t>(a->max_turn_seconds / real->world().dt()));
          if (!real->history().empty()) actual = as_prediction(real->history().back().outcome);
          j["actual_reason"] = real->history().empty() ? "" : real->history().back().reason;
        }
        j["actual"] = actual;
        ++confusion[game::to_string(h.prediction)][actual];
        matched += actual == game::to_string(h.prediction);
      }
      hints.push_back(j);
    }
    nlohmann::json out = {{"levels", a->levels},
                          {"seed", a->seed},
                          {"after_blocks", a->after},
                          {"state_hash", game::hash_to_hex(fork.state_hash())},
                          {"step", fork.step()},
                          {"hints", hints},
                          {"fork_seconds", fork_wall},
                          {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count()}};
    if (a->check) {
      out["confusion"] = confusion;
      out["matched"] = matched;
      out["tried"] = blocks.size();
    }
    std::cout << out.dump(2) << std::endl;
    return kExitOk;
  };
}

const bool kHints = register_command(
    {"hints", "try every legal block's push in forks of the physics; JSON predictions (--check: and play them)",
     43, setup_hints});

}  // namespace

}  // namespace jenga::app
