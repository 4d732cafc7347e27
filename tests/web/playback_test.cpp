// Recordings on the server (issue 19; web/playback.h): a viewer watches a
// recorded session through its own stream, bad requests change nothing, and
// a sessions folder the server cannot write leaves the game unrecorded with
// the reason in the state, not a server that fails to start.
#include "tests/web/test_server.h"

#include <gtest/gtest.h>

#include <fstream>

#include "game/game.h"
#include "game/session.h"

namespace jenga::web {
namespace {

using nlohmann::json;
using testing::code_of;
using testing::first_frame_id;
using testing::get_json;
using testing::post_json;
using testing::TestServer;

RuntimeOptions paused_runtime() {
  RuntimeOptions ro = testing::small_runtime();
  ro.paused = true;  // the live game does not move: only the playback does
  return ro;
}

// a finished 2.5 s session (one selected block) in `dir`, as `name`
void record(const std::filesystem::path& dir, const std::string& name) {
  game::GameOptions o;
  o.levels = 5;
  o.seed = 12;
  o.record_path = (dir / name).string();
  game::Game g(default_arm_model(), default_scene_def(), o);
  if (g.select(7)) throw std::runtime_error("block 7 refused");
  for (int i = 0; i < 1250; ++i) g.step();
  g.close_session();
}

// the same session with its motion taken out and the format set to 1
void strip_motion(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::ifstream in(from);
  std::ofstream out(to);
  bool first = true;
  for (std::string line; std::getline(in, line);) {
    if (first) {
      json h = json::parse(line);
      h["format"] = 1;
      h.erase("motion");
      out << h.dump() << "\n";
      first = false;
    } else if (line.find("\"type\":\"motion\"") == std::string::npos) {
      out << line << "\n";
    }
  }
}

std::string new_viewer(const TestServer& s) {
  const auto [status, v] = post_json(s, "/api/viewers", "");
  EXPECT_EQ(status, 201);
  return v.value("viewer", "");
}

TEST(Playback, AViewerWatchesARecordingAtItsOwnClockAndGoesBackToLive) {
  TestServer s("playback", paused_runtime(), {});
  record(s.dir, "rec.jsonl");
  const std::string v = new_viewer(s), other = new_viewer(s);
  auto [status, st] = post_json(s, "/api/playback",
                                R"({"viewer":")" + v + R"(","session":"rec.jsonl","t":1.0,"playing":false})");
  ASSERT_EQ(status, 200) << st.dump();
  EXPECT_EQ(st["session"], "rec.jsonl");
  EXPECT_NEAR(st["t"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(st["duration"].get<double>(), 2.5 - 0.002, 0.04);  // frames from step 1 to the last at 30 Hz
  EXPECT_EQ(st["playing"], false);
  EXPECT_EQ(st["cut"], false);
  EXPECT_EQ(st["format"], 2);
  EXPECT_EQ(st["recorded_by"], game::build_identity());
  // paused: the clock stays
  EXPECT_NEAR(get_json(s, "/api/playback?viewer=" + v)["t"].get<double>(), 1.0, 1e-9);
  // played at 8x: it runs to the end and stops there
  std::tie(status, st) = post_json(s, "/api/playback", R"({"viewer":")" + v + R"(","speed":8,"playing":true})");
  ASSERT_EQ(status, 200) << st.dump();
  json later;
  for (int i = 0; i < 200 && !(later = get_json(s, "/api/playback?viewer=" + v)).value("ended", false); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(later["ended"], true);
  EXPECT_EQ(later["playing"], false);
  EXPECT_NEAR(later["t"].get<double>(), later["duration"].get<double>(), 1e-9);
  // the other viewer still sees the live game
  EXPECT_EQ(get_json(s, "/api/playback?viewer=" + other)["live"], true);

  // its stream draws the recording: a click aimed at such a frame is refused
  const uint64_t frame = first_frame_id(s.port(), "/stream.mjpg?viewer=" + v + "&width=320&height=240");
  ASSERT_GT(frame, 0u);
  auto [sel, refused] =
      post_json(s, "/api/select", R"({"pixel":[160,120],"frame":)" + std::to_string(frame) + "}");
  EXPECT_EQ(sel, 409);
  EXPECT_EQ(code_of(refused), "frame_is_recording");
  std::tie(sel, refused) = post_json(s, "/api/select", R"({"pixel":[160,120],"viewer":")" + v + R"("})");
  EXPECT_EQ(code_of(refused), "frame_is_recording");
  // back to live: the live game's frames again
  std::tie(status, st) = post_json(s, "/api/playback", R"({"viewer":")" + v + R"(","live":true})");
  EXPECT_EQ(status, 200);
  EXPECT_EQ(get_json(s, "/api/playback?viewer=" + v)["live"], true);
  const uint64_t live = first_frame_id(s.port(), "/stream.mjpg?viewer=" + v + "&width=320&height=240");
  ASSERT_GT(live, frame);
  std::tie(sel, refused) = post_json(s, "/api/select", R"({"pixel":[1,1],"frame":)" + std::to_string(live) + "}");
  EXPECT_NE(code_of(refused), "frame_is_recording");
}

TEST(Playback, AViewersOwnPictureComesAtTheStreamRateAtMost) {
  // a recording playing changes its picture all the time: the render thread
  // draws it between the ticks of the shared view, once a tick at most
  TestServer s("playback_rate", paused_runtime(), {});
  record(s.dir, "rec.jsonl");
  const std::string v = new_viewer(s);
  const auto [status, st] = post_json(s, "/api/playback",
                                      R"({"viewer":")" + v + R"(","session":"rec.jsonl","speed":0.25,"playing":true})");
  ASSERT_EQ(status, 200) << st.dump();
  testing::StreamReader shared(s.port(), "/stream.mjpg?width=320&height=240");
  ASSERT_TRUE(shared.next());
  testing::StreamReader own(s.port(), "/stream.mjpg?viewer=" + v + "&width=320&height=240");
  ASSERT_TRUE(own.next());
  const auto begin = std::chrono::steady_clock::now();
  const uint64_t renders0 = s.runtime->renders();
  constexpr int kFrames = 30;
  for (int i = 0; i < kFrames; ++i) ASSERT_TRUE(own.next()) << "frame " << i;
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  // every frame drawn for this viewer (the live game stands still: its
  // frames are sent again, not drawn)
  EXPECT_GE(s.runtime->renders() - renders0, static_cast<uint64_t>(kFrames - 2));
  // and no more than the stream rate (30 a second)
  EXPECT_LE(kFrames, paused_runtime().stream_fps * took + 2) << kFrames << " frames in " << took << " s";
}

TEST(Playback, BadRequestsAreTypedErrorsAndChangeNothing) {
  TestServer s("playback_bad", paused_runtime(), {});
  record(s.dir, "rec.jsonl");
  strip_motion(s.dir / "rec.jsonl", s.dir / "old.jsonl");
  {
    // a chunk of the motion damaged in the middle (one base64 character)
    std::ifstream in(s.dir / "rec.jsonl");
    std::ofstream out(s.dir / "bad.jsonl");
    int chunks = 0;
    for (std::string line; std::getline(in, line);) {
      if (line.find("\"type\":\"motion\"") != std::string::npos && ++chunks == 2) {
        const size_t at = line.find("\"data\":\"") + 8 + 40;
        line[at] = line[at] == 'A' ? 'B' : 'A';
      }
      out << line << "\n";
    }
  }
  const std::string v = new_viewer(s);
  auto post = [&](const std::string& fields) { return post_json(s, "/api/playback", R"({"viewer":")" + v + "\"" + fields + "}"); };
  auto expect = [&](const std::string& fields, int status, const std::string& code, const std::string& words = "") {
    const auto [got, body] = post(fields);
    EXPECT_EQ(got, status) << fields << ": " << body.dump();
    EXPECT_EQ(code_of(body), code) << fields;
    if (!words.empty()) {
      EXPECT_NE(body["error"].value("message", "").find(words), std::string::npos) << body.dump();
    }
  };
  expect("", 409, "no_playback");                  // nothing playing yet: give a session
  expect(R"(,"session":"nope.jsonl")", 404, "unknown_session");
  expect(R"(,"session":"old.jsonl")", 422, "no_motion", "format 1");
  expect(R"(,"session":"bad.jsonl")", 422, "bad_session", "motion at line");
  expect(R"(,"session":"rec.jsonl","t":99)", 422, "out_of_range", "outside the recording");
  EXPECT_EQ(get_json(s, "/api/playback?viewer=" + v)["live"], true);  // none of them started one
  ASSERT_EQ(post(R"(,"session":"rec.jsonl","t":0.5,"playing":false)").first, 200);
  expect(R"(,"t":-1)", 422, "out_of_range");
  expect(R"(,"t":2.0,"speed":20)", 422, "out_of_range", "speed");  // neither field applied
  expect(R"(,"speed":0.1)", 422, "out_of_range");
  expect(R"(,"t":"soon")", 400, "bad_request");
  expect(R"(,"playing":"yes")", 400, "bad_request");
  const json st = get_json(s, "/api/playback?viewer=" + v);
  EXPECT_NEAR(st["t"].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(st["speed"], 1.0);
  EXPECT_EQ(post_json(s, "/api/playback", R"({"viewer":"v9-0000","session":"rec.jsonl"})").first, 404);
  EXPECT_EQ(post_json(s, "/api/playback", R"({"session":"rec.jsonl"})").first, 400);
  EXPECT_EQ(get_json(s, "/api/playback").is_object(), true);
  int status = 0;
  get_json(s, "/api/playback?viewer=v9-0000", &status);
  EXPECT_EQ(status, 404);
  // the live game is untouched by all of it
  const json state = get_json(s, "/api/state");
  EXPECT_EQ(state["turns"], 0);
  EXPECT_EQ(state["recording"]["on"], true);
}

TEST(Playback, SessionsListSayWhetherTheyEndedOrWereCut) {
  TestServer s("playback_list", paused_runtime(), {});
  record(s.dir, "done.jsonl");
  {
    // the server killed while it wrote: no end line, the last line half written
    std::ifstream in(s.dir / "done.jsonl");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.resize(text.rfind("{\"step\"") - 40);
    std::ofstream(s.dir / "cut.jsonl") << text;
  }
  const json list = get_json(s, "/api/sessions")["sessions"];
  std::map<std::string, json> by_id;
  for (const json& e : list) by_id[e["id"]] = e;
  EXPECT_EQ(by_id["done.jsonl"]["state"], "complete");
  EXPECT_EQ(by_id["cut.jsonl"]["state"], "cut");
  EXPECT_EQ(by_id["cut.jsonl"]["motion"], true);
  EXPECT_EQ(by_id[get_json(s, "/api/state")["session"]]["state"], "live");
  // a cut session plays up to its last recorded frame
  const std::string v = new_viewer(s);
  const auto [status, st] = post_json(s, "/api/playback", R"({"viewer":")" + v + R"(","session":"cut.jsonl"})");
  ASSERT_EQ(status, 200) << st.dump();
  EXPECT_EQ(st["cut"], true);
  EXPECT_GT(st["duration"].get<double>(), 0.5);
}

TEST(Recording, AnUnwritableSessionsFolderLeavesTheGameUnrecordedAndSaysWhy) {
  // a folder under a regular file can never be made (root or not)
  const auto file = std::filesystem::temp_directory_path() / ("jenga_not_a_dir_" + std::to_string(::getpid()));
  std::ofstream(file) << "x";
  RuntimeOptions ro = testing::small_runtime();
  ro.sessions_dir = (file / "sessions").string();
  GameRuntime runtime(default_arm_model(), default_scene_def(), ro);  // does not throw
  runtime.start();
  const json state = runtime.published()->state_json();
  EXPECT_EQ(state["recording"]["on"], false);
  const std::string why = state["recording"].value("error", "");
  EXPECT_NE(why.find((file / "sessions").string()), std::string::npos) << why;
  EXPECT_NE(why.find("not recorded"), std::string::npos) << why;
  // and the game plays on
  const uint64_t step = runtime.published()->snapshot.step;
  for (int i = 0; i < 200 && runtime.published()->snapshot.step == step; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_GT(runtime.published()->snapshot.step, step);
  runtime.stop();
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace jenga::web
