// The hints on the server (issue 20; GET/POST api/hints): off until asked,
// bad input changes nothing, a set of hints is only ever served for the
// tower it was computed from, and the look-ahead opponent keeps them on and
// records its choices.
#include "tests/web/test_server.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace jenga::web {
namespace {

using nlohmann::json;
using testing::code_of;
using testing::get_json;
using testing::post_json;
using testing::TestServer;

RuntimeOptions hinted_runtime() {
  RuntimeOptions ro = testing::small_runtime();
  ro.hint_low_priority = false;  // other tests run beside: the forks must not wait for an idle CPU
  return ro;
}

// polls `path` until `done` holds (or the deadline passes), checking `each` answer
json poll_until(const TestServer& s, const std::string& path, const std::function<bool(const json&)>& done,
                const std::function<void(const json&)>& each, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds * testing::kSlowdown);
  json last;
  while (std::chrono::steady_clock::now() < until) {
    last = get_json(s, path);
    each(last);
    if (done(last)) return last;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return last;
}

TEST(HintsRoutes, OffUntilAskedAndBadInputChangesNothing) {
  RuntimeOptions ro = hinted_runtime();
  ro.paused = true;
  TestServer s("hints_off", ro, {});
  json h = get_json(s, "/api/hints");
  EXPECT_EQ(h["status"], "off");
  EXPECT_FALSE(h["on"].get<bool>());
  EXPECT_TRUE(h["hints"].empty());
  for (const std::string body : {"nope", "{}", R"({"on":"yes"})", R"({"on":1})"}) {
    const auto [status, answer] = post_json(s, "/api/hints", body);
    EXPECT_EQ(status, 400) << body;
    EXPECT_FALSE(code_of(answer).empty()) << body;
  }
  EXPECT_EQ(get_json(s, "/api/hints")["status"], "off");
  EXPECT_EQ(get_json(s, "/api/state")["hints"]["on"], false);
  // a lookahead game is for autoplay only
  const auto [status, answer] = post_json(s, "/api/game", R"({"mode":"one-player","autoplay":"lookahead"})");
  EXPECT_EQ(status, 422);
  EXPECT_EQ(code_of(answer), "bad_autoplay");
}

TEST(HintsRoutes, HintsAreOnlyServedForTheTowerTheyWereComputedFrom) {
  TestServer s("hints_state", hinted_runtime(), {});
  ASSERT_EQ(post_json(s, "/api/hints", R"({"on":true})").first, 200);
  // every answer: hints only with the state they are of
  auto consistent = [](const json& h) {
    if (!h["hints"].empty()) {
      EXPECT_TRUE(h["status"] == "computing" || h["status"] == "ready") << h.dump();
      EXPECT_TRUE(h.contains("state_hash"));
    }
  };
  const json ready = poll_until(s, "/api/hints", [](const json& h) { return h["status"] == "ready"; }, consistent, 240);
  ASSERT_EQ(ready["status"], "ready") << ready.dump();
  ASSERT_EQ(ready["tried"], ready["total"]);
  ASSERT_GT(ready["total"].get<int>(), 3);
  const std::string old_hash = ready["state_hash"];
  const std::string old_key = ready["rest_key"];
  // the picture's state agrees: the same tower
  EXPECT_EQ(get_json(s, "/api/state")["rest_key"], old_key);

  // a turn: from its start on, the old hints are never served again
  const uint32_t block = ready["hints"][0]["block"];
  const auto [status, answer] = post_json(s, "/api/select", json({{"block", block}}).dump());
  ASSERT_EQ(status, 202) << answer.dump();
  bool saw_waiting = false;
  const json next = poll_until(
      s, "/api/hints",
      [&](const json& h) { return saw_waiting && h["status"] == "ready"; },
      [&](const json& h) {
        if (h["status"] == "waiting") saw_waiting = true;
        if (!h["hints"].empty()) {
          EXPECT_NE(h["state_hash"], old_hash) << "the hints of the tower before the turn were served after it";
          EXPECT_NE(h["rest_key"], old_key);
        }
      },
      300);
  EXPECT_TRUE(saw_waiting);
  ASSERT_EQ(next["status"], "ready") << next.dump();
  EXPECT_NE(next["state_hash"], old_hash);
  // the runtime's own view of it: whatever it publishes, hints and state agree
  const auto p = s.runtime->published();
  ASSERT_TRUE(p->hints);
  EXPECT_EQ(p->hints->rest_key, p->rest_key);
}

TEST(HintsRoutes, TheLookaheadOpponentKeepsItsHintsOnAndRecordsItsChoices) {
  RuntimeOptions ro = hinted_runtime();
  ro.mode = game::Mode::kAutoplay;
  ro.lookahead = true;
  TestServer s("hints_lookahead", ro, {});
  EXPECT_EQ(get_json(s, "/api/hints")["on"], true);
  const auto [status, answer] = post_json(s, "/api/hints", R"({"on":false})");
  EXPECT_EQ(status, 409);
  EXPECT_EQ(code_of(answer), "hints_needed");
  // its first choice starts a turn once the hints are in
  const json state = poll_until(
      s, "/api/state", [](const json& st) { return !st["turn"].is_null() || !st["history"].empty(); },
      [](const json&) {}, 300);
  ASSERT_TRUE(!state["turn"].is_null() || !state["history"].empty()) << state["hints"].dump();
  // recorded as a select of the look-ahead opponent, in a session that says so
  std::ifstream in(s.dir / state["session"].get<std::string>());
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(R"("source":"lookahead")"), std::string::npos);
  EXPECT_NE(text.str().find(R"("autoplay":"lookahead")"), std::string::npos);
}

}  // namespace
}  // namespace jenga::web
