// jenga play / jenga replay: headless games and bit-exact replays.
#include <chrono>
#include <iostream>
#include <map>
#include <memory>

#include "app/command.h"
#include "game/game.h"
#include "game/hint_worker.h"
#include "game/hints.h"
#include "game/replay.h"
#include "web/codec.h"
#include "robots/model_io.h"

namespace jenga::app {

namespace {

struct PlayArgs {
  int levels = 18;
  uint64_t seed = 1;
  bool autoplay = false;
  std::string autoplay_mode = "honest";
  int hint_threads = 2;
  bool build = false;
  int turns = 5;
  std::string record;
  std::vector<uint32_t> blocks;
  double max_turn_seconds = 60.0;
  game::TurnDef turn;
};

std::function<int()> setup_play(CLI::App& cmd) {
  auto a = std::make_shared<PlayArgs>();
  cmd.add_option("--levels", a->levels, "tower levels")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd.add_option("--seed", a->seed, "seed of the tower tolerances, planners and autoplay")->capture_default_str();
  cmd.add_flag("--autoplay", a->autoplay, "the robots choose every block");
  cmd.add_option("--autoplay-mode", a->autoplay_mode,
                 "honest: the robots' own careful choice; lookahead: each choice from the hints, every candidate "
                 "block tried first in forks of the physics (implies --autoplay)")
      ->capture_default_str()
      ->check(CLI::IsMember({"honest", "lookahead"}));
  cmd.add_option("--hint-threads", a->hint_threads, "lookahead: forks at once")->capture_default_str()->check(CLI::Range(1, 16));
  cmd.add_option("--turns", a->turns, "turns to play (the game may end sooner)")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd.add_option("--record", a->record, "write the session (JSON Lines) to this file");
  cmd.add_flag("--build", a->build,
               "build mode: the stacker builds the tower from blocks scattered on the table, found by the camera");
  cmd.add_option("--blocks", a->blocks,
                 "the blocks to take, in order (instead of --autoplay); with --build: how many to scatter (24 or 54)")
      ->delimiter(',');
  cmd.add_option("--max-turn-seconds", a->max_turn_seconds, "simulated seconds after which a turn is abandoned")
      ->capture_default_str();
  cmd.add_option("--tight-force", a->turn.tight_force,
                 "N of stick force early in a push that marks a block at the top level tight (it grows by "
                 "--tight-force-per-level for each level above the block)")
      ->capture_default_str();
  cmd.add_option("--tight-force-per-level", a->turn.tight_force_per_level, "N the tight threshold grows per level above the block")
      ->capture_default_str();
  cmd.add_option("--watch-moved", a->turn.watch_moved,
                 "m another block may slide while a block is pushed or pulled before the arm stops and backs off "
                 "(the turn ends risky)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd.add_option("--watch-pull", a->turn.watch_pull,
                 "watch the pull too (true/false): when the level above comes along, the stacker puts the block back")
      ->capture_default_str();
  cmd.add_option("--refuse-tipping", a->turn.refuse_tipping,
                 "refuse a block that would tip over the edge of the level under it once pushed out for the cup "
                 "(true/false)")
      ->capture_default_str();
  cmd.add_flag("--queue", [a](int64_t) { a->turn.autoplay_queue = true; },
               "autoplay: queue the next block as soon as the block in play is in the cup (the pusher sets off "
               "for it while the stacker carries); by default autoplay chooses once the turn is over");
  return [a] {
    const bool lookahead = a->autoplay_mode == "lookahead";
    if (lookahead) {
      if (a->build) throw BadInput("--autoplay-mode lookahead: not with --build");
      if (!a->blocks.empty()) throw BadInput("--autoplay-mode lookahead: the robots choose; give no --blocks");
      a->autoplay = true;
    }
    int build_blocks = 24;
    if (a->build) {
      if (a->blocks.size() > 1) throw BadInput("--blocks: with --build, give one count (24 or 54)");
      if (!a->blocks.empty()) build_blocks = static_cast<int>(a->blocks[0]);
      if (build_blocks != 24 && build_blocks != 54)
        throw BadInput("--blocks: with --build, 24 or 54 blocks (got " + std::to_string(build_blocks) + ")");
      a->blocks.clear();
    } else if (!a->autoplay && a->blocks.empty()) {
      throw BadInput("give --autoplay, --blocks ID,ID,... or --build");
    }
    const ArmModel& model = default_arm_model();
    const SceneDef scene = default_scene_def();
    game::GameOptions o;
    o.levels = a->levels;
    o.seed = a->seed;
    o.mode = a->build ? game::Mode::kBuild : a->autoplay ? game::Mode::kAutoplay : game::Mode::kOnePlayer;
    o.build.blocks = build_blocks;
    o.autoplay_after_build = a->build && a->autoplay;
    o.record_path = a->record;
    o.turn = a->turn;
    o.lookahead = lookahead;
    std::unique_ptr<game::Game> g;
    try {
      g = std::make_unique<game::Game>(model, scene, o);
    } catch (const std::invalid_argument& e) {
      throw BadInput(e.what());
    }
    const auto wall0 = std::chrono::steady_clock::now();
    if (a->build) {
      // the build first: a line when it ends (per-block sim times), then the turns
      while (g->building()) g->step();
      const game::BuildProgress p = *g->build_progress();
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      nlohmann::json line = {{"build", true}, {"ok", p.ok}, {"placed", p.placed}, {"total", p.total},
                             {"looks", p.looks}, {"reason", p.reason}, {"sim_seconds", p.end_time - p.start_time},
                             {"sim_seconds_per_block", p.placed ? (p.end_time - p.start_time) / p.placed : 0.0},
                             {"block_seconds", p.block_seconds}, {"wall_seconds", wall},
                             {"levels", g->rules().top_level() + 1}};
      if (!p.failure.empty()) line["failure"] = p.failure;
      std::cout << line.dump() << std::endl;
      if (!p.ok || !a->autoplay) a->turns = 0;
    }
    const uint64_t max_steps = static_cast<uint64_t>(a->max_turn_seconds / g->world().dt());
    int played = 0, standing = 0, tight = 0, risky = 0;
    auto t0 = std::chrono::steady_clock::now();
    size_t printed = g->history().size();
    // prints the turns that ended since the last call
    const auto report = [&] {
      for (; printed < g->history().size() && played < a->turns; ++printed) {
        const auto& r = g->history()[printed];
        nlohmann::json line = web::turn_json(r);
        const auto now = std::chrono::steady_clock::now();
        line["wall_seconds"] = std::chrono::duration<double>(now - t0).count();
        t0 = now;
        std::cout << line.dump() << std::endl;
        ++played;
        standing += r.outcome == game::Outcome::kStanding;
        tight += r.outcome == game::Outcome::kTight;
        risky += r.outcome == game::Outcome::kRisky;
      }
    };
    double hint_wall = 0;
    int hint_runs = 0;
    if (lookahead) {
      // between turns, every candidate is tried in forks of the physics and
      // the best predicted is chosen; the game waits (headless: no wall clock)
      game::HintWorkerOptions wo;
      wo.threads = a->hint_threads;
      wo.low_priority = false;
      game::HintWorker worker(model, wo);
      while (played < a->turns && !g->over()) {
        std::vector<uint32_t> blocks;
        for (const auto& c : g->autoplay_candidates()) blocks.push_back(c.block);
        if (blocks.empty()) blocks = game::legal_blocks(*g);
        if (blocks.empty()) break;
        const auto h0 = std::chrono::steady_clock::now();
        worker.start(game::fork_source(*g), blocks);
        std::map<uint32_t, game::Hint> hints = worker.wait()->hints;
        hint_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - h0).count();
        ++hint_runs;
        bool started = false;
        while (!started) {
          const auto choice = game::lookahead_choice(*g, hints);
          if (!choice) break;
          const auto refused = g->select(*choice, "lookahead");
          started = !refused;
          if (refused) {
            std::cout << nlohmann::json({{"block", *choice}, {"refused", refused->code}, {"message", refused->message}}).dump()
                      << "\n";
            hints.erase(*choice);
            if (refused->code != "cannot_take") break;
          }
        }
        if (!started) break;
        g->run_turn(max_steps);
        if (g->busy()) {
          std::cout << nlohmann::json({{"error", "turn did not finish within --max-turn-seconds"}}).dump() << "\n";
          break;
        }
        report();
      }
    } else if (a->autoplay) {
      // the robots choose inside the step, and queue the next push while the
      // stacker carries: turns overlap, so the results are printed as they end
      uint64_t since_result = 0;
      while (played < a->turns && !g->over()) {
        const size_t before = g->history().size();
        g->step();
        since_result = g->history().size() > before ? 0 : since_result + 1;
        report();
        // nothing left to choose (a turn that failed at once is in the history)
        if (!g->busy() && g->history().size() == before) break;
        if (since_result > max_steps) {
          std::cout << nlohmann::json({{"error", "turn did not finish within --max-turn-seconds"}}).dump() << "\n";
          break;
        }
      }
      report();
    }
    for (size_t k = 0; !a->autoplay && k < a->blocks.size() && played < a->turns && !g->over(); ++k) {
      if (const auto refused = g->select(a->blocks[k])) {
        std::cout << nlohmann::json({{"block", a->blocks[k]}, {"refused", refused->code},
                                     {"message", refused->message}}).dump() << "\n";
        continue;
      }
      g->run_turn(max_steps);
      if (g->busy()) {
        std::cout << nlohmann::json({{"error", "turn did not finish within --max-turn-seconds"}}).dump() << "\n";
        break;
      }
      report();
    }
    g->close_session();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    nlohmann::json summary = {{"summary", true},
                              {"turns", played},
                              {"standing", standing},
                              {"tight", tight},
                              {"risky", risky},
                              {"fallen", g->over() && g->over_reason().empty()},
                              {"mode", game::to_string(o.mode)},
                              {"autoplay_mode", a->autoplay ? a->autoplay_mode : ""},
                              {"score", g->score(0)},
                              {"sim_seconds", g->world().time()},
                              {"wall_seconds", wall},
                              {"real_time_factor", g->world().time() / std::max(wall, 1e-9)},
                              {"state_hash", game::hash_to_hex(g->world().state_hash())}};
    if (!a->record.empty()) summary["session"] = a->record;
    if (lookahead) {
      summary["hint_runs"] = hint_runs;
      summary["hint_wall_seconds"] = hint_wall;
    }
    if (!g->over_reason().empty()) summary["over_reason"] = g->over_reason();
    std::cout << summary.dump() << std::endl;
    if (a->build && !g->build_progress()->ok) return kExitFailure;
    return kExitOk;
  };
}

std::function<int()> setup_replay(CLI::App& cmd) {
  auto path = std::make_shared<std::string>();
  auto scene_path = std::make_shared<std::string>();
  cmd.add_option("session", *path, "a session file (JSON Lines) written by play or serve")->required();
  cmd.add_option("--scene", *scene_path, "the scene file to replay with; the built-in one by default");
  return [path, scene_path] {
    const SceneDef scene = scene_or_default(*scene_path);
    game::Session s;
    try {
      // a session cut by a crash replays up to its last line
      s = game::read_session(*path, /*allow_truncated=*/true);
    } catch (const game::SessionError& e) {
      throw BadInput(std::string(e.kind_name()) + ": " + e.what());
    }
    const auto wall0 = std::chrono::steady_clock::now();
    game::ReplayReport r;
    try {
      r = game::replay_session(s, default_arm_model(), scene);
    } catch (const game::SessionError& e) {
      throw BadInput(std::string(e.kind_name()) + ": " + e.what());  // a header it cannot be played from
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    nlohmann::json out = {{"ok", r.ok},       {"steps", r.steps},     {"hashes_checked", r.hashes_checked},
                          {"commands", r.commands}, {"turns", r.turns.size()}, {"message", r.message},
                          {"wall_seconds", wall},  {"recorded_by", s.header.build},
                          {"format", s.header.format}, {"motion", s.has_motion()}, {"cut", !s.complete}};
    if (r.first_mismatch_step) out["first_mismatch_step"] = *r.first_mismatch_step;
    std::cout << out.dump(2) << "\n";
    return r.ok ? kExitOk : kExitFailure;
  };
}

const bool kPlay = register_command({"play", "play headless: autoplay or given blocks, JSON per turn", 40, setup_play});
const bool kReplay = register_command({"replay", "re-run a session and check every state hash", 41, setup_replay});

}  // namespace

}  // namespace jenga::app
