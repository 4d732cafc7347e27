// The game routes (web/game_routes.cpp): a select is decided by the sim
// thread and the answer is that decision, however many arrive at once.
#include "web/game_routes.h"

#include <gtest/gtest.h>

#include <latch>
#include <thread>

#include "game/game.h"
#include "tests/web/test_server.h"

namespace jenga::web {
namespace {

using nlohmann::json;

constexpr int kLevels = 8;
constexpr uint64_t kSeed = 1;
constexpr int kClients = 6;

RuntimeOptions paused_runtime(game::Mode mode) {
  RuntimeOptions ro = testing::small_runtime();
  ro.levels = kLevels;
  ro.seed = kSeed;
  ro.mode = mode;
  ro.paused = true;  // only accepted commands change the state
  // these tests are about what is decided, not how fast: a select that plans
  // slowly (a loaded machine, a sanitizer) must not push the others past the wait
  ro.decision_wait = std::chrono::seconds(60 * testing::kSlowdown);
  return ro;
}

// blocks the game would take on a fresh tower of the server's first game
// (each tried on a game of its own: the stacker's take is planned when
// selected, and a block it could not take is refused as cannot_take)
std::vector<uint32_t> takeable_blocks(game::Mode mode, size_t count) {
  game::GameOptions o;
  o.levels = kLevels;
  o.seed = kSeed;
  o.mode = mode;
  std::vector<uint32_t> out;
  for (int level = 2; level < kLevels - 1 && out.size() < count; ++level) {
    for (int slot : {1, 0, 2}) {
      const uint32_t id = static_cast<uint32_t>(level * 3 + slot);
      game::Game g(default_arm_model(), default_scene_def(), o);
      if (!g.select(id) && out.size() < count) out.push_back(id);
    }
  }
  return out;
}

struct Answer {
  uint32_t block = 0;
  int status = 0;
  json body;
};

// every client sends its select at the same moment
std::vector<Answer> select_at_once(const testing::TestServer& server, const std::vector<uint32_t>& blocks) {
  std::vector<Answer> answers(blocks.size());
  std::latch go(static_cast<std::ptrdiff_t>(blocks.size()));
  std::vector<std::thread> threads;
  for (size_t i = 0; i < blocks.size(); ++i) {
    threads.emplace_back([&, i] {
      httplib::Client c = server.client();
      const std::string body = json({{"block", blocks[i]}}).dump();
      go.arrive_and_wait();
      const auto r = c.Post("/api/select", body, "application/json");
      answers[i].block = blocks[i];
      if (!r) return;
      answers[i].status = r->status;
      answers[i].body = json::parse(r->body, nullptr, false);
    });
  }
  for (std::thread& t : threads) t.join();
  return answers;
}

json state(const testing::TestServer& server) { return json::parse(server.client().Get("/api/state")->body); }

TEST(GameRoutes, SixSelectsAtOnceInATwoPlayerGame_OneStartsAndFiveAreBusy) {
  const std::vector<uint32_t> blocks = takeable_blocks(game::Mode::kTwoPlayer, kClients);
  ASSERT_EQ(blocks.size(), static_cast<size_t>(kClients));
  testing::TestServer server("game_routes_two", paused_runtime(game::Mode::kTwoPlayer), {});
  const std::vector<Answer> answers = select_at_once(server, blocks);
  int accepted = 0, busy = 0;
  const json s = state(server);
  for (const Answer& a : answers) {
    if (a.status == 202) {
      ++accepted;
      EXPECT_TRUE(a.body["accepted"].get<bool>());
      EXPECT_FALSE(a.body["queued"].get<bool>());
      EXPECT_EQ(a.body["block"], a.block);
      // the 202 is true: the game has that block in play
      EXPECT_EQ(s["turn"]["block"], a.block);
    } else {
      EXPECT_EQ(a.status, 409) << a.body.dump();
      EXPECT_EQ(a.body["error"]["code"], "busy") << a.body.dump();
      ++busy;
    }
  }
  EXPECT_EQ(accepted, 1);
  EXPECT_EQ(busy, kClients - 1);
  EXPECT_TRUE(s["next"].is_null());
}

TEST(GameRoutes, SixSelectsAtOnceInAOnePlayerGame_OneStartsOneQueuesAndFourAreBusy) {
  const std::vector<uint32_t> blocks = takeable_blocks(game::Mode::kOnePlayer, kClients);
  ASSERT_EQ(blocks.size(), static_cast<size_t>(kClients));
  testing::TestServer server("game_routes_one", paused_runtime(game::Mode::kOnePlayer), {});
  const std::vector<Answer> answers = select_at_once(server, blocks);
  int started = 0, queued = 0, busy = 0;
  const json s = state(server);
  for (const Answer& a : answers) {
    if (a.status == 202) {
      EXPECT_EQ(a.body["block"], a.block);
      if (a.body["queued"].get<bool>()) {
        ++queued;
        EXPECT_EQ(s["next"]["block"], a.block);  // next in line, as the answer said
      } else {
        ++started;
        EXPECT_EQ(s["turn"]["block"], a.block);
      }
    } else {
      EXPECT_EQ(a.status, 409) << a.body.dump();
      EXPECT_EQ(a.body["error"]["code"], "busy") << a.body.dump();
      ++busy;
    }
  }
  EXPECT_EQ(started, 1);
  EXPECT_EQ(queued, 1);
  EXPECT_EQ(busy, kClients - 2);
}

TEST(GameRoutes, RefusalsComeBackAsTheirStatusAndChangeNothing) {
  testing::TestServer server("game_routes_refusals", paused_runtime(game::Mode::kOnePlayer), {});
  httplib::Client c = server.client();
  // the top level: illegal, in words
  auto r = c.Post("/api/select", json({{"block", (kLevels - 1) * 3 + 1}}).dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(json::parse(r->body)["error"]["code"], "illegal");
  r = c.Post("/api/select", R"({"block": 999})", "application/json");
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(json::parse(r->body)["error"]["code"], "unknown_block");
  const json s = state(server);
  EXPECT_TRUE(s["turn"].is_null());
  EXPECT_TRUE(s["next"].is_null());
  // the state says the same as the answers did: the one policy
  int seen = 0;
  for (const json& b : s["tower"])
    if (b["id"] == (kLevels - 1) * 3 + 1) {
      ++seen;
      EXPECT_FALSE(b["legal"].get<bool>());
      EXPECT_EQ(b["why_not_code"], "illegal");
    }
  EXPECT_EQ(seen, 1);
}

TEST(GameRoutes, OnceTheSimThreadHasStoppedACommandIsRefusedAtOnce) {
  const std::vector<uint32_t> blocks = takeable_blocks(game::Mode::kOnePlayer, 1);
  ASSERT_EQ(blocks.size(), 1u);
  testing::TestServer server("game_routes_stopped", paused_runtime(game::Mode::kOnePlayer), {});
  server.runtime->stop();
  const auto t0 = std::chrono::steady_clock::now();
  // a wait far longer than the answer may take: it must come at once, not by timing out
  const auto answer = server.runtime->select(blocks[0], std::chrono::seconds(30));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  ASSERT_TRUE(answer.has_value());
  ASSERT_TRUE(answer->refusal.has_value());
  EXPECT_EQ(answer->refusal->code, "shutting_down");
  EXPECT_TRUE(server.runtime->published()->game.turn == std::nullopt);
}

TEST(GameRoutes, ASelectNotTakenInTimeIsDroppedNotApplied) {
  const std::vector<uint32_t> blocks = takeable_blocks(game::Mode::kTwoPlayer, 2);
  ASSERT_EQ(blocks.size(), 2u);
  testing::TestServer server("game_routes_dropped", paused_runtime(game::Mode::kTwoPlayer), {});
  // no wait at all: the sim thread may or may not have taken it first
  const auto first = server.runtime->select(blocks[0], std::chrono::milliseconds(0));
  const auto second = server.runtime->select(blocks[1]);
  ASSERT_TRUE(second.has_value()) << "the sim thread took nothing within the normal wait";
  const json s = state(server);
  if (first) {
    // taken after all: its answer was the decision, and the second is busy
    ASSERT_FALSE(first->refusal) << first->refusal->message;
    ASSERT_TRUE(second->refusal);
    EXPECT_EQ(second->refusal->code, "busy");
    EXPECT_EQ(s["turn"]["block"], blocks[0]);
  } else {
    // dropped: the game never saw it, so the second one starts
    EXPECT_FALSE(second->refusal) << second->refusal->message;
    EXPECT_EQ(s["turn"]["block"], blocks[1]);
  }
}

TEST(GameRoutes, ANewGameIsUnderWayWhenItsAnswerComes) {
  testing::TestServer server("game_routes_new_game", paused_runtime(game::Mode::kOnePlayer), {});
  httplib::Client c = server.client();
  const auto r = c.Post("/api/game", R"({"levels": 5, "seed": 9, "mode": "two-player"})", "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const json s = state(server);
  EXPECT_EQ(s["levels"], 5);
  EXPECT_EQ(s["seed"], 9);
  EXPECT_EQ(s["mode"], "two-player");
  EXPECT_EQ(s["tower"].size(), 15u);
}

}  // namespace
}  // namespace jenga::web
