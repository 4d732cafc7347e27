// jenga hints: what the push of each legal block would do, tried in forks of
// the physics (game/hints.h), as JSON; with --check, each block is then also
// played for real (a fresh game brought to the same state) and compared.
#include <chrono>
#include <iostream>
#include <map>
#include <memory>

#include "app/command.h"
#include "game/hint_worker.h"
#include "game/hints.h"
#include "game/session.h"
#include "robots/model_io.h"
#include "web/codec.h"

namespace jenga::app {

namespace {

struct HintsArgs {
  int levels = 18;
  uint64_t seed = 1;
  std::vector<uint32_t> after;   // blocks played first, in order
  int after_autoplay = 0;        // then this many turns chosen by the honest autoplay
  std::vector<uint32_t> blocks;  // the blocks to try (default: every legal one)
  double max_turn_seconds = 120.0;
  bool check = false;       // each block played for real in a game brought to the same state
  bool check_fork = false;  // each block's whole turn played in a fork of the state
  int threads = 2;
};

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
  for (int k = 0; k < a.after_autoplay; ++k) {
    // as the game's own autoplay: a block the stacker could not take is not
    // chosen again until the tower changes; another is, until one starts
    std::optional<uint32_t> b;
    for (;;) {
      b = g->autoplay_choice();
      if (!b) throw BadInput("--after-autoplay: no legal block is left after " + std::to_string(k) + " turns");
      const auto refused = g->select(*b, "autoplay");
      if (!refused) break;
      if (refused->code != "cannot_take") throw BadInput("--after-autoplay: " + refused->message);
    }
    g->run_turn(max_steps);
    if (g->over())
      throw BadInput("--after-autoplay: the game is over after " + std::to_string(k + 1) + " turns (block " +
                     std::to_string(*b) + "); try fewer turns or another seed");
  }
  return g;
}

// the blocks played so far, in order (to bring another game to the same state)
std::vector<uint32_t> played_blocks(const game::Game& g) {
  std::vector<uint32_t> out;
  for (const game::TurnResult& r : g.history()) out.push_back(r.block);
  return out;
}

std::function<int()> setup_hints(CLI::App& cmd) {
  auto a = std::make_shared<HintsArgs>();
  cmd.add_option("--levels", a->levels, "tower levels")->capture_default_str()->check(CLI::Range(3, 40));
  cmd.add_option("--seed", a->seed, "seed of the tower tolerances and planners")->capture_default_str();
  cmd.add_option("--after-blocks", a->after, "blocks played first, in order (comma separated)")->delimiter(',');
  cmd.add_option("--blocks", a->blocks, "the blocks to try (default: every legal one)")->delimiter(',');
  cmd.add_option("--after-autoplay", a->after_autoplay, "then this many turns chosen by the honest autoplay")
      ->check(CLI::Range(0, 200));
  cmd.add_flag("--check", a->check, "play every tried block for real too, in a game brought to the same state, and compare "
               "(slow: the game is replayed for each block)");
  cmd.add_flag("--check-in-fork", a->check_fork, "compare with each block's whole turn played in a fork of the state "
               "(an exact copy of it: the same result as --check, without replaying the game)");
  cmd.add_option("--threads", a->threads, "forks at once")->capture_default_str()->check(CLI::Range(1, 16));
  return [a] {
    const auto wall0 = std::chrono::steady_clock::now();
    std::unique_ptr<game::Game> g = brought_to(*a);
    std::vector<uint32_t> blocks = a->blocks.empty() ? game::legal_blocks(*g) : a->blocks;
    for (const uint32_t b : blocks)
      if (const auto why = g->selection_refusal(b)) throw BadInput("--blocks: block " + std::to_string(b) + ": " + why->message);
    if (a->check && a->check_fork) throw BadInput("give --check or --check-in-fork, not both");
    const auto source = game::fork_source(*g);
    const auto fork0 = std::chrono::steady_clock::now();
    game::HintWorkerOptions wo;
    wo.threads = a->threads;
    wo.low_priority = false;
    game::HintWorker worker(default_arm_model(), wo);
    worker.start(source, blocks);
    const std::shared_ptr<const game::HintSet> set = worker.wait();
    const double fork_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - fork0).count();
    nlohmann::json hints = nlohmann::json::array();
    std::map<std::string, std::map<std::string, int>> confusion;  // predicted -> actual -> count
    int matched = 0;
    double sim_seconds = 0;
    std::unique_ptr<game::HintFork> player;  // --check-in-fork
    if (a->check_fork) player = std::make_unique<game::HintFork>(default_arm_model(), source);
    for (const uint32_t b : blocks) {
      const game::Hint& h = set->hints.at(b);
      sim_seconds += h.sim_seconds;
      nlohmann::json j = web::hint_json(h);
      if (a->check || a->check_fork) {
        std::string actual = "failed";
        if (a->check_fork) {
          const game::TurnResult r = player->play_block(b, a->max_turn_seconds);
          actual = game::to_string(game::prediction_of(r.outcome));
          j["actual_reason"] = r.reason;
        } else {
          // the real turn, from the same state in a game of its own
          HintsArgs same = *a;
          same.after = played_blocks(*g);
          same.after_autoplay = 0;
          std::unique_ptr<game::Game> real = brought_to(same);
          if (const auto refused = real->select(b)) {
            actual = refused->code == "cannot_take" ? "failed" : refused->code;
          } else {
            real->run_turn(static_cast<uint64_t>(a->max_turn_seconds / real->world().dt()));
            if (!real->history().empty()) actual = game::to_string(game::prediction_of(real->history().back().outcome));
            j["actual_reason"] = real->history().empty() ? "" : real->history().back().reason;
          }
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
                          {"after_autoplay", a->after_autoplay},
                          {"played", played_blocks(*g)},
                          {"state_hash", game::hash_to_hex(source->state_hash)},
                          {"step", source->step},
                          {"hints", hints},
                          {"threads", worker.threads()},
                          {"fork_seconds", fork_wall},
                          {"fork_sim_seconds", sim_seconds},
                          {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count()}};
    if (a->check || a->check_fork) {
      out["check"] = a->check ? "real" : "fork";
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
