// Sessions outlive the physics that made them (issue 19). The format-2
// fixtures in tests/fixtures/sessions/v2 are never re-recorded: every later
// build must still draw them from their recorded motion, whatever its
// physics would do with them now (no bit-exact replay is asserted here; a
// future build may diverge, and that is the point). And a change of
// behaviour on purpose, the tower's friction: the replay says where it
// diverges and that the motion is still there, and the motion exports whole.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/imaging/png_codec.h"
#include "engine/video/video_reader.h"
#include "game/replay.h"
#include "tests/export/fixture.h"
#include "web/session_export.h"

namespace jenga {
namespace {

using test::TempDir;

constexpr int kWidth = 160, kHeight = 96, kFps = 10;
// mean absolute difference (levels of 255) that says two frames differ: the
// renderer is deterministic, so identical states give 0; over each v2
// fixture the arms and blocks moving change its frames by 11 to 19 levels
// against its first frame (measured)
constexpr double kMovedTolerance = 2.0;
// the tower's wood-on-wood friction for "behaviour changed on purpose":
// the scene's 0.4 halved (any change makes the settled tower differ)
constexpr double kChangedBlockMu = 0.2;
constexpr int kChangedSteps = 1500;  // 3 s at dt 2 ms

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// the committed v2 fixtures, by name
std::vector<std::string> v2_fixtures() {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(JENGA_V2_FIXTURES_DIR))
    if (e.path().extension() == ".jsonl") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(FixtureMotion, TheV2FixturesAreAllThere) {
  EXPECT_EQ(v2_fixtures(),
            (std::vector<std::string>{"autoplay.jsonl", "build.jsonl", "one_player.jsonl"}));
}

// each fixture, drawn from its recorded motion as PNG frames: one frame per
// 1/fps of the recording, and the pictures change (the arms move)
class FixtureMotionExport : public ::testing::TestWithParam<std::string> {};

TEST_P(FixtureMotionExport, ExportsFromItsRecordedMotion) {
  const std::string name = GetParam();
  const game::Session s = game::read_session(std::string(JENGA_V2_FIXTURES_DIR) + "/" + name);
  EXPECT_EQ(s.header.format, 2);
  EXPECT_TRUE(s.complete);
  ASSERT_TRUE(s.has_motion());
  const SceneDef scene = default_scene_def();
  TempDir out;
  web::ExportOptions o;
  o.source = web::ExportSource::kMotion;
  o.width = kWidth;
  o.height = kHeight;
  o.fps = kFps;
  o.frames_dir = out.file("frames");
  const web::ExportResult r = web::export_session(s, default_arm_model(), scene, "", o);
  const double duration = static_cast<double>(s.motion.back().to_step) * scene.physics.dt;
  const auto expected = static_cast<int64_t>(std::floor(duration * kFps + 1e-6));
  EXPECT_GT(expected, 5 * kFps) << "a fixture of more than 5 s";
  EXPECT_EQ(r.plan.source, web::ExportSource::kMotion);
  EXPECT_EQ(r.replay.steps, 0u);  // no physics ran
  EXPECT_EQ(r.frames, expected);
  int64_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(o.frames_dir))
    files += e.path().extension() == ".png";
  EXPECT_EQ(files, expected);
  // the largest change from the first frame, over ten frames spread along the session
  const Image first = read_png(o.frames_dir + "/frame_000000.png");
  double moved = 0.0;
  for (int64_t k = 1; k <= 10; ++k) {
    char frame[32];
    std::snprintf(frame, sizeof frame, "/frame_%06lld.png",
                  static_cast<long long>(k * (r.frames - 1) / 10));
    moved = std::max(moved, test::mean_abs_diff(first, read_png(o.frames_dir + frame)));
  }
  std::cout << name << ": " << r.frames << " frames, largest change from frame 0: " << moved
            << "\n";
  EXPECT_GT(moved, kMovedTolerance);
}

INSTANTIATE_TEST_SUITE_P(V2, FixtureMotionExport, ::testing::ValuesIn(v2_fixtures()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param.substr(0, info.param.find('.'));
                         });

// a session recorded by this build: an 8-level tower, a player's block,
// 3 s of its turn, hashes every 100 steps
std::string record_short_session(const std::string& path) {
  game::GameOptions o;
  o.levels = 8;
  o.seed = 11;
  o.hash_every = 100;
  o.record_path = path;
  game::Game g(default_arm_model(), default_scene_def(), o);
  for (int i = 0; i < 50; ++i) g.step();
  const auto refused = g.select(13);
  if (refused) throw std::runtime_error("block 13 refused: " + refused->message);
  while (g.world().step_count() < kChangedSteps) g.step();
  g.close_session();
  return path;
}

SceneDef changed_scene() {
  SceneDef s = default_scene_def();
  s.physics.block_block.mu = kChangedBlockMu;
  return s;
}

class ExportChangedPhysics : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    record_short_session(dir_->file("s.jsonl"));
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string session() { return dir_->file("s.jsonl"); }
  static TempDir* dir_;
};
TempDir* ExportChangedPhysics::dir_ = nullptr;

// the tower's friction changed: the replay reports where it diverges and
// that the recorded motion is still there; drawn from it, the session exports whole
TEST_F(ExportChangedPhysics, TheReplayDivergesAndTheMotionStillExports) {
  const game::Session s = game::read_session(session());
  // with the scene it was recorded with: bit for bit
  ASSERT_TRUE(game::replay_session(s, default_arm_model(), default_scene_def()).ok);
  const game::ReplayReport r = game::replay_session(s, default_arm_model(), changed_scene());
  EXPECT_FALSE(r.ok);
  ASSERT_TRUE(r.first_mismatch_step.has_value()) << r.message;
  EXPECT_LE(*r.first_mismatch_step, static_cast<uint64_t>(kChangedSteps));
  EXPECT_NE(r.message.find("diverges at step " + std::to_string(*r.first_mismatch_step)),
            std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("still viewable and exportable"), std::string::npos) << r.message;
  std::cout << r.message << "\n";

  TempDir out;
  web::ExportOptions o;  // source auto: the recorded motion
  o.width = kWidth;
  o.height = kHeight;
  o.fps = kFps;
  const web::ExportResult e =
      web::export_session(s, default_arm_model(), changed_scene(), out.file("a.mp4"), o);
  EXPECT_EQ(e.plan.source, web::ExportSource::kMotion);
  const auto expected =  // 3 s at 10 fps
      static_cast<int64_t>(
          std::floor(kChangedSteps * default_scene_def().physics.dt * kFps + 1e-6));
  EXPECT_EQ(e.frames, expected);
  EXPECT_EQ(probe_video(out.file("a.mp4")).frames, expected);
  // by re-simulation the same export stops at the divergence, naming it
  o.source = web::ExportSource::kReplay;
  try {
    web::export_session(s, default_arm_model(), changed_scene(), out.file("b.mp4"), o);
    FAIL() << "a replayed export of a session whose physics diverges";
  } catch (const web::ExportError& x) {
    EXPECT_EQ(x.kind(), web::ExportError::Kind::kMismatch);
    EXPECT_NE(std::string(x.what()).find("diverges at step"), std::string::npos) << x.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out.file("b.mp4")));
}

// the same through `jenga replay S --scene F`: exit 1 and the step in its JSON
TEST_F(ExportChangedPhysics, JengaReplayWithTheChangedSceneFileSaysWhereItDiverges) {
  TempDir work;
  nlohmann::json scene = nlohmann::json::parse(slurp(asset_path("scene.json")));
  scene["physics"]["contacts"]["block_block"]["mu"] = kChangedBlockMu;
  const std::string scene_file = work.file("scene.json");
  std::ofstream(scene_file) << scene.dump(1);
  auto replay = [&](const std::string& args, int& code) {
    const std::string o = work.file("stdout");
    const int status = std::system(
        (std::string(JENGA_BIN) + " replay " + args + " >" + o + " 2>/dev/null").c_str());
    code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return nlohmann::json::parse(slurp(o));
  };
  int code = -1;
  const nlohmann::json same = replay(session() + " --scene " + asset_path("scene.json"), code);
  EXPECT_EQ(code, 0) << same.dump();
  EXPECT_EQ(same["ok"], true);
  const nlohmann::json changed = replay(session() + " --scene " + scene_file, code);
  EXPECT_EQ(code, 1) << changed.dump();
  EXPECT_EQ(changed["ok"], false);
  ASSERT_TRUE(changed.contains("first_mismatch_step")) << changed.dump();
  const std::string message = changed["message"];
  EXPECT_NE(message.find("diverges at step " +
                         std::to_string(changed["first_mismatch_step"].get<uint64_t>())),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("still viewable and exportable"), std::string::npos) << message;
  EXPECT_EQ(changed["motion"], true);
}

}  // namespace
}  // namespace jenga
