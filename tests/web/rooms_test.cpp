// Rooms, viewers and connection limits (issue 18; web/rooms.h, web/viewers.h,
// web/http_transport.h): many games on one server, each viewer its own
// camera, and clients that cannot take the server's workers.
#include "tests/web/test_server.h"

#include <gtest/gtest.h>

#include <regex>

#include "engine/render/pick.h"
#include "game/game.h"

namespace jenga::web {
namespace {

using nlohmann::json;
using testing::TestServer;

constexpr int kLevels = 6;
constexpr uint64_t kSeed = 4;

RuntimeOptions paused_runtime() {
  RuntimeOptions ro = testing::small_runtime();
  ro.levels = kLevels;
  ro.seed = kSeed;
  ro.paused = true;  // only accepted commands change the state (rooms made by the server too)
  ro.decision_wait = std::chrono::seconds(60 * testing::kSlowdown);
  return ro;
}

using testing::code_of;
using testing::first_frame_id;
using testing::get_json;
using testing::post_json;

// a block the first game would take (the stacker's take is planned when selected)
uint32_t takeable_block() {
  game::GameOptions o;
  o.levels = kLevels;
  o.seed = kSeed;
  for (const uint32_t id : {7u, 4u, 10u, 6u, 8u}) {
    game::Game g(default_arm_model(), default_scene_def(), o);
    if (!g.select(id)) return id;
  }
  return 7;
}

// the pixel of a block's centre in a camera's picture
Eigen::Vector2d pixel_of(const Published& p, uint32_t block, const Camera& cam) {
  return *cam.project(p.snapshot.blocks.at(block).X_WB.translation());
}

// a block whose centre both cameras see (a pick there names it), where the
// other camera's picture shows something else; -1 if none
int seen_by_both(const Published& p, const Camera& a, const Camera& b) {
  for (uint32_t id = 0; id < p.boxes.size(); ++id) {
    const Eigen::Vector2d pa = pixel_of(p, id, a), pb = pixel_of(p, id, b);
    const auto ha = pick_block(a, pa.x(), pa.y(), p.boxes), hb = pick_block(b, pb.x(), pb.y(), p.boxes);
    const auto ab = pick_block(b, pa.x(), pa.y(), p.boxes);
    if (ha && hb && ha->id == id && hb->id == id && (!ab || ab->id != id)) return static_cast<int>(id);
  }
  return -1;
}

TEST(Rooms, AreCreatedListedDescribedAndClosed) {
  TestServer s("rooms_crud", paused_runtime(), {});
  auto c = s.client();
  auto made = c.Post("/api/rooms", R"({"name":"class A","levels":4,"seed":3,"mode":"two-player"})", "application/json");
  ASSERT_TRUE(made);
  ASSERT_EQ(made->status, 201) << made->body;
  const json room = json::parse(made->body)["room"];
  const std::string id = room["id"];
  EXPECT_TRUE(std::regex_match(id, std::regex("local-[0-9a-f]{6}"))) << id;
  EXPECT_EQ(made->get_header_value("Location"), "/rooms/" + id + "/");
  EXPECT_EQ(room["name"], "class A");
  EXPECT_EQ(room["mode"], "two-player");
  EXPECT_EQ(room["levels"], 4);

  const json list = get_json(s, "/api/rooms");
  ASSERT_EQ(list["rooms"].size(), 2u);
  EXPECT_EQ(list["rooms"][0]["id"], "main");
  EXPECT_EQ(list["rooms"][1]["id"], id);
  // the room's game is its own: its state says so, the default room's is unchanged
  EXPECT_EQ(get_json(s, "/rooms/" + id + "/api/state")["levels"], 4);
  EXPECT_EQ(get_json(s, "/api/state")["levels"], kLevels);
  EXPECT_EQ(get_json(s, "/rooms/main/api/state")["levels"], kLevels);
  // its session is recorded under its own name
  const std::string session = get_json(s, "/rooms/" + id + "/api/state")["session"];
  EXPECT_NE(session.find(id), std::string::npos) << session;

  int status = 0;
  EXPECT_EQ(get_json(s, "/api/rooms/" + id, &status)["mode"], "two-player");
  auto closed = c.Delete("/api/rooms/" + id);
  ASSERT_TRUE(closed);
  EXPECT_EQ(closed->status, 200);
  EXPECT_EQ(code_of(get_json(s, "/rooms/" + id + "/api/state", &status)), "unknown_room");
  EXPECT_EQ(status, 404);
  EXPECT_EQ(c.Delete("/api/rooms/" + id)->status, 404);
  EXPECT_EQ(c.Delete("/api/rooms/main")->status, 409);
  // the session file stays when its room closes
  EXPECT_TRUE(std::filesystem::exists(s.dir / session));
  EXPECT_EQ(get_json(s, "/api/rooms")["rooms"].size(), 1u);
}

TEST(Rooms, BadInputIsRefusedInWordsAndChangesNothing) {
  ServerOptions so;
  so.rooms.max_rooms = 2;
  TestServer s("rooms_bad", paused_runtime(), so);
  const std::string hash = get_json(s, "/api/state")["state_hash"];
  int status = 0;
  EXPECT_EQ(code_of(get_json(s, "/rooms/NOT_AN_ID/api/state", &status)), "bad_room_id");
  EXPECT_EQ(status, 400);
  EXPECT_EQ(code_of(get_json(s, "/rooms/nosuchroom/api/state", &status)), "unknown_room");
  EXPECT_EQ(status, 404);
  EXPECT_EQ(code_of(post_json(s, "/rooms/nosuchroom/api/select", R"({"block":7})").second), "unknown_room");
  EXPECT_EQ(post_json(s, "/api/rooms", R"({"mode":"chess"})").first, 422);
  EXPECT_EQ(post_json(s, "/api/rooms", R"({"levels":"tall"})").first, 400);
  EXPECT_EQ(post_json(s, "/api/rooms", R"({"name":5})").first, 400);
  EXPECT_EQ(post_json(s, "/api/rooms", R"({"levels":100000})").first, 422);
  // the cap: the default room and one more
  ASSERT_EQ(post_json(s, "/api/rooms", "{}").first, 201);
  auto full = s.client().Post("/api/rooms", "{}", "application/json");
  ASSERT_TRUE(full);
  EXPECT_EQ(full->status, 503);
  EXPECT_EQ(code_of(json::parse(full->body)), "too_many_rooms");
  EXPECT_FALSE(full->get_header_value("Retry-After").empty());

  // viewers: camera values out of range, unknown viewers, a frame not kept
  const auto [made, v] = post_json(s, "/api/viewers", "");
  ASSERT_EQ(made, 201);
  const std::string viewer = v["viewer"];
  EXPECT_EQ(post_json(s, "/api/camera", R"({"viewer":")" + viewer + R"(","elevation":3})").first, 422);
  EXPECT_EQ(post_json(s, "/api/camera", R"({"viewer":")" + viewer + R"(","distance":-1})").first, 422);
  EXPECT_EQ(post_json(s, "/api/camera", R"({"viewer":"v999","azimuth":1})").first, 404);
  EXPECT_EQ(post_json(s, "/api/camera", R"({"viewer":")" + viewer + R"(","follow":")" + viewer + R"("})").first, 422);
  EXPECT_EQ(post_json(s, "/api/camera", R"({"viewer":")" + viewer + R"(","azimuth":1,"reset":true})").first, 400);
  EXPECT_EQ(post_json(s, "/api/select", R"({"pixel":[10,10],"frame":123456789})").first, 410);
  EXPECT_EQ(post_json(s, "/api/select", R"({"pixel":[10,10],"viewer":"v999"})").first, 404);
  EXPECT_EQ(code_of(get_json(s, "/api/pick?x=1&y=1&frame=99999999", &status)), "frame_gone");
  EXPECT_EQ(status, 410);
  EXPECT_EQ(code_of(get_json(s, "/stream.mjpg?viewer=v999", &status)), "unknown_viewer");
  EXPECT_EQ(get_json(s, "/api/state")["state_hash"], hash);
  EXPECT_EQ(get_json(s, "/api/rooms")["rooms"].size(), 2u);
  // the viewer's camera was never changed by the refusals
  EXPECT_EQ(get_json(s, "/api/viewers")["viewers"][0]["own_camera"], false);
}

TEST(Rooms, ASelectInOneRoomStartsATurnInThatRoomOnly) {
  TestServer s("rooms_select", paused_runtime(), {});
  const uint32_t block = takeable_block();
  const auto [made, room] = post_json(s, "/api/rooms", "{}");
  ASSERT_EQ(made, 201);
  const std::string base = "/rooms/" + std::string(room["room"]["id"]);
  const auto [status, answer] = post_json(s, base + "/api/select", R"({"block":)" + std::to_string(block) + "}");
  ASSERT_EQ(status, 202) << answer.dump();
  EXPECT_EQ(get_json(s, base + "/api/state")["turn"]["block"], block);
  EXPECT_TRUE(get_json(s, "/api/state")["turn"].is_null());
  // and the other way round
  ASSERT_EQ(post_json(s, "/api/select", R"({"block":)" + std::to_string(block) + "}").first, 202);
  EXPECT_EQ(get_json(s, "/api/state")["turn"]["block"], block);
}

TEST(Viewers, EachViewerTurnsOnlyItsOwnPictureAndPicksWithIt) {
  TestServer s("rooms_viewers", paused_runtime(), {});
  GameRuntime& rt = *s.runtime;
  const std::string v1 = post_json(s, "/api/viewers", "").second["viewer"];
  const std::string v2 = post_json(s, "/api/viewers", "").second["viewer"];
  const std::string v3 = post_json(s, "/api/viewers", "").second["viewer"];
  const json default_camera = get_json(s, "/api/state")["camera"];
  // v2 orbits to the other side of the tower
  const auto [moved, cam] = post_json(s, "/api/camera", R"({"viewer":")" + v2 + R"(","azimuth":2.3})");
  ASSERT_EQ(moved, 200) << cam.dump();
  // a block both pictures show, in different places
  const auto p = rt.published();
  const int seen = seen_by_both(*p, rt.stream_camera(), rt.viewer_camera(v2));
  ASSERT_GE(seen, 0);
  const uint32_t block = static_cast<uint32_t>(seen);
  const Eigen::Vector2d px = pixel_of(*p, block, rt.stream_camera());
  const std::string at = "x=" + std::to_string(px.x()) + "&y=" + std::to_string(px.y());
  EXPECT_DOUBLE_EQ(cam["azimuth"], 2.3);
  EXPECT_EQ(get_json(s, "/api/state")["camera"], default_camera);
  EXPECT_DOUBLE_EQ(rt.view_of(v1).azimuth, rt.view().azimuth);
  EXPECT_DOUBLE_EQ(rt.view_of(v2).azimuth, 2.3);
  // v1's click lands where it did; v2's click at the same pixel reads v2's picture
  EXPECT_EQ(get_json(s, "/api/pick?" + at + "&viewer=" + v1)["block"], block);
  const Eigen::Vector2d px2 = pixel_of(*p, block, rt.viewer_camera(v2));
  EXPECT_NE(get_json(s, "/api/pick?" + at + "&viewer=" + v2)["block"], block);
  // a click in a picture of another size (a stream re-opening) says the size it saw
  const Eigen::Vector2d small = pixel_of(*p, block, picture_camera(rt.view_of(v2), 480, 272));
  EXPECT_EQ(get_json(s, "/api/pick?x=" + std::to_string(small.x()) + "&y=" + std::to_string(small.y()) +
                        "&viewer=" + v2 + "&width=480&height=272")["block"],
            block);
  const auto [sized, chosen] = post_json(s, "/api/select", R"({"viewer":")" + v2 + R"(","size":[480,272],"pixel":[)" +
                                                               std::to_string(small.x()) + "," +
                                                               std::to_string(small.y()) + "]}");
  EXPECT_NE(code_of(chosen), "no_block") << chosen.dump();
  EXPECT_EQ(post_json(s, "/api/select", R"({"viewer":")" + v2 + R"(","size":[20,20],"pixel":[1,1]})").first, 422);
  EXPECT_EQ(get_json(s, "/api/pick?x=" + std::to_string(px2.x()) + "&y=" + std::to_string(px2.y()) +
                        "&viewer=" + v2)["block"],
            block);

  // v3 follows v2 (a presenter); a cycle is refused; reset brings v3 back
  ASSERT_EQ(post_json(s, "/api/camera", R"({"viewer":")" + v3 + R"(","follow":")" + v2 + R"("})").first, 200);
  EXPECT_DOUBLE_EQ(rt.view_of(v3).azimuth, 2.3);
  post_json(s, "/api/camera", R"({"viewer":")" + v2 + R"(","azimuth":-2.0})");
  EXPECT_DOUBLE_EQ(rt.view_of(v3).azimuth, -2.0);
  const auto [cycle, why] = post_json(s, "/api/camera", R"({"viewer":")" + v2 + R"(","follow":")" + v3 + R"("})");
  EXPECT_EQ(cycle, 422);
  EXPECT_EQ(code_of(why), "bad_follow");
  ASSERT_EQ(post_json(s, "/api/camera", R"({"viewer":")" + v3 + R"(","reset":true})").first, 200);
  EXPECT_DOUBLE_EQ(rt.view_of(v3).azimuth, rt.view().azimuth);
  const json viewers = get_json(s, "/api/viewers")["viewers"];
  ASSERT_EQ(viewers.size(), 3u);
  EXPECT_EQ(viewers[0]["own_camera"], false);
  EXPECT_EQ(viewers[1]["own_camera"], true);
  EXPECT_EQ(viewers[2]["own_camera"], false);
}

TEST(Viewers, AClickNamesTheFrameItWasAimedAtAndIsReadWithThatFramesCamera) {
  TestServer s("rooms_frames", paused_runtime(), {});
  GameRuntime& rt = *s.runtime;
  const std::string v = post_json(s, "/api/viewers", "").second["viewer"];
  post_json(s, "/api/camera", R"({"viewer":")" + v + R"(","azimuth":1.9})");
  const uint64_t frame = first_frame_id(s.port(), "/stream.mjpg?viewer=" + v + "&width=480&height=320");
  ASSERT_GT(frame, 0u);
  const auto record = rt.frame(frame);
  ASSERT_TRUE(record);
  EXPECT_EQ(record->camera.width, 480);
  EXPECT_EQ(record->camera.height, 320);
  // the viewer turns away after the frame went out: a click on the frame still
  // reads the frame's picture
  post_json(s, "/api/camera", R"({"viewer":")" + v + R"(","azimuth":-0.3})");
  const int seen = seen_by_both(*record->state, record->camera, rt.viewer_camera(v));
  ASSERT_GE(seen, 0);
  const uint32_t block = static_cast<uint32_t>(seen);
  const Eigen::Vector2d px = pixel_of(*record->state, block, record->camera);
  const std::string at = "x=" + std::to_string(px.x()) + "&y=" + std::to_string(px.y());
  EXPECT_EQ(get_json(s, "/api/pick?" + at + "&frame=" + std::to_string(frame))["block"], block);
  EXPECT_NE(get_json(s, "/api/pick?" + at + "&viewer=" + v)["block"], block);
}

// a stream request on a connection of its own, held open until closed
int open_stream(int port, const std::string& path) {
  const int fd = testing::connect_local(port);
  if (fd < 0) return -1;
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: x\r\n\r\n";
  ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
  return fd;
}

TEST(Streams, TheSizeAskedIsRoundedAndKeepsItsShape) {
  EXPECT_EQ(stream_size(960, 540).width, 960);
  const StreamSize big = stream_size(3200, 2000);
  EXPECT_LE(big.width * big.height, kMaxStreamPixels + 16 * 2000);
  EXPECT_NEAR(static_cast<double>(big.width) / big.height, 1.6, 0.03);
  const StreamSize tall = stream_size(390, 5000);
  EXPECT_LE(tall.height, kMaxStreamHeight);
  EXPECT_GE(tall.width, kMinStreamSide);
  EXPECT_EQ(stream_size(10, 10).width, kMinStreamSide);
  // a 16:9 picture is the view as it is; a taller one shows at least as much across
  const OrbitView v;
  EXPECT_DOUBLE_EQ(picture_camera(v, 960, 540).fy, orbit_camera(v, 960, 540).fy);
  const Camera wide = picture_camera(v, 960, 540), phone = picture_camera(v, 384, 320);
  EXPECT_NEAR(wide.width / wide.fx, phone.width / phone.fx, 1e-9);
}

TEST(Streams, AnUnchangedPictureIsSentAgainNotDrawnAgain) {
  TestServer s("rooms_repeat", paused_runtime(), {});
  GameRuntime& rt = *s.runtime;
  testing::StreamReader stream(s.port(), "/stream.mjpg?width=320&height=240");
  // the paused world stands still: one drawing, its frame sent again under new ids
  std::vector<testing::StreamFrame> still;
  for (int i = 0; i < 6; ++i)
    if (auto f = stream.next()) still.push_back(*f);
  ASSERT_EQ(still.size(), 6u);
  for (size_t i = 1; i < still.size(); ++i) {
    EXPECT_GT(still[i].id, still[i - 1].id);
    EXPECT_EQ(still[i].jpeg, still[0].jpeg);
  }
  EXPECT_GE(rt.repeats(), 5u);
  EXPECT_EQ(rt.renders(), 1u);
  // a sent-again frame picks with the camera it was drawn with
  const auto record = rt.frame(still.back().id);
  ASSERT_TRUE(record);
  EXPECT_EQ(record->camera.width, 320);
  EXPECT_EQ(record->camera.height, 240);
  // the picture changes (the selected block is drawn highlighted): drawn anew,
  // on the same stream
  ASSERT_EQ(post_json(s, "/api/select", R"({"block":)" + std::to_string(takeable_block()) + "}").first, 202);
  std::optional<testing::StreamFrame> changed;
  for (int i = 0; i < 30 && !changed; ++i) {
    auto f = stream.next();
    if (!f) break;
    if (f->jpeg != still[0].jpeg) changed = f;
  }
  ASSERT_TRUE(changed);
  EXPECT_EQ(rt.renders(), 2u);
}

TEST(Streams, PicturesAndEventsAreBudgetedApartPerRoom) {
  ServerOptions so;
  so.max_room_pictures = 1;
  TestServer s("rooms_streams", paused_runtime(), so);
  const std::string room = "/rooms/" + std::string(post_json(s, "/api/rooms", "{}").second["room"]["id"]);
  const int held = open_stream(s.port(), "/stream.mjpg");
  for (int i = 0; i < 500 && s.server->active_pictures() < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(s.server->active_pictures(), 1);
  auto second = s.client().Get("/stream.mjpg");
  ASSERT_TRUE(second);
  EXPECT_EQ(second->status, 503);
  EXPECT_EQ(code_of(json::parse(second->body)), "too_many_streams");
  EXPECT_FALSE(second->get_header_value("Retry-After").empty());
  // the other room has its own budget, and events have theirs
  EXPECT_GT(first_frame_id(s.port(), room + "/stream.mjpg"), 0u);
  const auto events = testing::raw_exchange(s.port(), "GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n",
                                            std::chrono::milliseconds(1500), false);
  EXPECT_EQ(events.status, 200) << events.head;
  ::close(held);
}

TEST(Rooms, ARoomNobodyUsesClosesAndKeepsItsSession) {
  ServerOptions so;
  // a second idle closes a room: time enough to open its stream after making it
  so.rooms.idle = std::chrono::seconds(1 * testing::kSlowdown);
  so.rooms.sweep = std::chrono::milliseconds(50);
  TestServer s("rooms_idle", paused_runtime(), so);
  const json room = post_json(s, "/api/rooms", "{}").second["room"];
  const std::string id = room["id"], session = room["session"];
  // watched: it stays open through many sweeps
  const int held = open_stream(s.port(), "/rooms/" + id + "/api/events");
  for (int i = 0; i < 500 && s.server->active_events() < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(s.server->active_events(), 1);
  // watched for longer than the idle time, through many sweeps
  std::this_thread::sleep_for(std::chrono::milliseconds(1500 * testing::kSlowdown));
  ASSERT_TRUE(s.server->rooms().find(id)) << "a watched room closed";
  ::close(held);  // noticed at the stream's next ping
  for (int i = 0; i < 1000 && s.server->rooms().find(id); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_FALSE(s.server->rooms().find(id)) << "an idle room stayed open";
  EXPECT_TRUE(s.server->rooms().find("main")) << "the default room never closes";
  EXPECT_TRUE(std::filesystem::exists(s.dir / session));
}

// a connection from 127.0.0.1 that sends half a request and stalls
int half_open(int port) {
  const int fd = testing::connect_local(port);
  if (fd < 0) return -1;
  const std::string partial = "GET /api/state HTTP/1.1\r\nHost: x\r\n";
  ::send(fd, partial.data(), partial.size(), MSG_NOSIGNAL);
  return fd;
}

// what the server does with the connection: waits up to `ms` for it to answer or close
std::string outcome(int fd, int ms) {
  std::string got;
  char buf[4096];
  while (true) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, ms) <= 0) return got + "(still open)";
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return got + "(closed)";
    got.append(buf, static_cast<size_t>(n));
  }
}

TEST(Connections, AnAddressOverItsCapIsRefusedAndAStalledRequestLosesItsConnection) {
  ServerOptions so;
  so.connections.per_address = 3;
  so.connections.request_deadline_ms = 1500;  // long enough to see all three held on a loaded machine
  TestServer s("rooms_connections", paused_runtime(), so);
  // the server's own ready check has gone (its connection counted against the cap)
  for (int i = 0; i < 500 && s.server->connections() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::vector<int> stalled;
  for (int i = 0; i < 3; ++i) stalled.push_back(half_open(s.port()));
  for (int i = 0; i < 500 && s.server->connections() < 3; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(s.server->connections(), 3) << "refused " << s.server->refused_connections();
  // the fourth from the same address is answered 503 and closed
  const auto refused = testing::raw_exchange(s.port(), "GET /api/state HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(refused.status, 503) << refused.bytes;
  EXPECT_NE(refused.body.find("too_many_connections"), std::string::npos);
  EXPECT_EQ(s.server->refused_connections(), 1u);
  // the stalled ones lose their connections at the deadline (well before the
  // 5 s read timeout each byte would otherwise get)
  for (int fd : stalled) {
    const std::string o = outcome(fd, 4000 * testing::kSlowdown);
    EXPECT_NE(o.find("(closed)"), std::string::npos) << o;
    ::close(fd);
  }
  for (int i = 0; i < 500 && s.server->connections() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(s.server->connections(), 0);
  EXPECT_EQ(s.client().Get("/api/state")->status, 200);
}

TEST(Connections, IdleKeepAliveConnectionsGiveTheirWorkersUpToWaitingOnes) {
  ServerOptions so;
  so.max_pictures = 1;  // three workers in all
  so.max_events = 1;
  so.rest_threads = 1;
  TestServer s("rooms_keepalive", paused_runtime(), so);
  for (int i = 0; i < 500 && s.server->connections() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  // three clients each get an answer and keep their connections open: every
  // worker waits for its client's next request (for up to 2 s, keep-alive)
  std::vector<int> idle;
  for (int i = 0; i < 3; ++i) {
    const int fd = open_stream(s.port(), "/api/rooms");
    ASSERT_GE(fd, 0);
    char buf[4096];
    pollfd p{fd, POLLIN, 0};
    ASSERT_GT(::poll(&p, 1, 10000 * testing::kSlowdown), 0);
    ASSERT_GT(::recv(fd, buf, sizeof buf, 0), 0);
    idle.push_back(fd);
  }
  ASSERT_EQ(s.server->connections(), 3);
  // a fourth client is answered as soon as an idle connection gives way, not
  // when the keep-alive runs out
  const auto start = std::chrono::steady_clock::now();
  const auto answer = testing::raw_exchange(s.port(), "GET /api/rooms HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(answer.status, 200);
  EXPECT_LT(waited, 1.5 * testing::kSlowdown) << "the fourth waited for a keep-alive to run out";
  for (int fd : idle) ::close(fd);
}

}  // namespace
}  // namespace jenga::web
