// The recorded motion (game/motion.h): the codec, random access, what a game
// writes, and a recording that meets a full disk.
#include "game/motion.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <random>

#include "game/game.h"
#include "game/replay.h"
#include "game/session.h"
#include "robots/model_io.h"

namespace jenga::game {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("jenga_motion_test_" + name + "_" + std::to_string(::getpid())))
      .string();
}

// frames of a made-up scene: three blocks, one of them sliding and turning,
// one arm moving; `seed` varies the numbers
std::vector<MotionFrame> sample_frames(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<MotionFrame> frames;
  MotionFrame f;
  for (uint32_t id = 0; id < 3; ++id) {
    MotionBlock b;
    b.id = id;
    b.p_W = Eigen::Vector3d(u(rng), u(rng), 0.1 + 0.015 * id);
    b.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitZ()));
    b.size = Eigen::Vector3d(0.075, 0.025, 0.015);
    f.blocks.push_back(b);
  }
  f.q[0] << 0.1, -1.2, 1.0, -1.4, -1.57, 0.0;
  f.q[1] << -0.2, -1.0, 1.1, -1.6, -1.57, 0.3;
  for (int k = 0; k < n; ++k) {
    f.step = motion_frame_step(k, 30, 0.002);
    f.blocks[1].p_W.x() += 0.001 * (1 + u(rng));
    f.blocks[1].q_WB = f.blocks[1].q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()));
    f.q[0][2] += 0.002 + 0.001 * u(rng);
    f.highlighted = k < n / 2 ? std::vector<uint32_t>{1} : std::vector<uint32_t>{};
    f.held[1] = k >= n / 3 ? std::optional<uint32_t>(1) : std::nullopt;
    frames.push_back(f);
  }
  return frames;
}

std::vector<MotionChunk> encode(const std::vector<MotionFrame>& frames, int chunk_frames) {
  MotionEncoder enc({30, chunk_frames});
  std::vector<MotionChunk> out;
  for (const MotionFrame& f : frames)
    if (auto c = enc.add(f)) out.push_back(*c);
  if (auto c = enc.flush()) out.push_back(*c);
  return out;
}

TEST(Motion, FramesComeBackWithinTheQuantization) {
  const auto frames = sample_frames(75, 20261220);
  const auto chunks = encode(frames, 30);
  ASSERT_EQ(chunks.size(), 3u);  // 30 + 30 + 15
  EXPECT_EQ(chunks[2].frames, 15);
  std::vector<MotionFrame> back;
  for (const MotionChunk& c : chunks)
    for (const MotionFrame& f : decode_motion_chunk(c)) back.push_back(f);
  ASSERT_EQ(back.size(), frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(back[k].step, frames[k].step);
    ASSERT_EQ(back[k].blocks.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(back[k].blocks[i].id, frames[k].blocks[i].id);
      EXPECT_LE((back[k].blocks[i].p_W - frames[k].blocks[i].p_W).cwiseAbs().maxCoeff(), 5e-6 + 1e-12);
      EXPECT_LE(back[k].blocks[i].q_WB.angularDistance(frames[k].blocks[i].q_WB), 2e-4);
      EXPECT_LE((back[k].blocks[i].size - frames[k].blocks[i].size).cwiseAbs().maxCoeff(), 5e-6 + 1e-12);
    }
    for (int a = 0; a < kNumArms; ++a)
      EXPECT_LE((back[k].q[a] - frames[k].q[a]).cwiseAbs().maxCoeff(), 5e-6 + 1e-12);
    EXPECT_EQ(back[k].highlighted, frames[k].highlighted);
    EXPECT_EQ(back[k].held[1], frames[k].held[1]);
    EXPECT_FALSE(back[k].held[0].has_value());
  }
}

TEST(Motion, TheSameFramesGiveTheSameBytes) {
  const auto a = encode(sample_frames(40, 7), 30);
  const auto b = encode(sample_frames(40, 7), 30);
  const auto c = encode(sample_frames(40, 8), 30);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].data, b[i].data);
  EXPECT_NE(a[0].data, c[0].data);
}

TEST(Motion, StillBlocksCostNothingAfterAChunksFirstFrame) {
  // 54 resting blocks and idle arms: after the first frame each frame is a
  // few bytes, so a chunk of a still tower is far smaller than one that moves
  std::vector<MotionFrame> still;
  MotionFrame f;
  for (uint32_t id = 0; id < 54; ++id)
    f.blocks.push_back({id, Eigen::Vector3d(0.01 * (id % 3), 0, 0.015 * (id / 3)), Eigen::Quaterniond::Identity(),
                        Eigen::Vector3d(0.075, 0.025, 0.015)});
  for (int k = 0; k < 30; ++k) {
    f.step = motion_frame_step(k, 30, 0.002);
    still.push_back(f);
  }
  const auto one = encode({still.front()}, 30);
  const auto all = encode(still, 30);
  // 29 more frames cost under 4 bytes each (compressed, base64)
  EXPECT_LT(all[0].data.size(), one[0].data.size() + 29 * 4);
}

TEST(Motion, DamagedChunksAreRefusedNamingWhatIsWrong) {
  const MotionChunk good = encode(sample_frames(30, 3), 30)[0];
  auto refused = [](MotionChunk c, const std::string& words) {
    c.line = 17;
    try {
      decode_motion_chunk(c);
      ADD_FAILURE() << "decoded a damaged chunk (" << words << ")";
    } catch (const MotionError& e) {
      EXPECT_NE(std::string(e.what()).find("motion at line 17"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  MotionChunk c = good;
  c.data = "not base64!";
  refused(c, "base64");
  c = good;
  c.data = base64_encode(base64_decode(good.data)->substr(0, base64_decode(good.data)->size() / 2));
  refused(c, "cut off");
  c = good;
  {
    std::string raw = *base64_decode(good.data);
    raw[raw.size() / 2] = static_cast<char>(raw[raw.size() / 2] ^ 0x5a);
    c.data = base64_encode(raw);
  }
  refused(c, "corrupted");
  c = good;
  c.frames = 29;
  refused(c, "holds 30 frames");
  c = good;
  c.to_step += 1;
  refused(c, "last frame");
}

TEST(Motion, Base64RoundTripsAndRefusesBadText) {
  for (const std::string& s : std::vector<std::string>{"", "a", "ab", "abc", "abcd", std::string("\0\xff\x10", 3)})
    EXPECT_EQ(base64_decode(base64_encode(s)), s);
  EXPECT_EQ(base64_encode("Man"), "TWFu");
  EXPECT_EQ(base64_encode("Ma"), "TWE=");
  EXPECT_FALSE(base64_decode("TWF"));
  EXPECT_FALSE(base64_decode("TW=u"));
  EXPECT_FALSE(base64_decode("TW*u"));
}

TEST(Motion, ATrackInterpolatesBetweenFramesAndAcrossChunks) {
  const auto frames = sample_frames(60, 11);
  const MotionTrack track(encode(frames, 30));
  EXPECT_EQ(track.first_step(), frames.front().step);
  EXPECT_EQ(track.last_step(), frames.back().step);
  // at a recorded step: that frame
  const MotionFrame at = track.sample(static_cast<double>(frames[10].step));
  EXPECT_NEAR(at.q[0][2], frames[10].q[0][2], 1e-5);
  // half way between the last frame of chunk 0 and the first of chunk 1
  const double mid = 0.5 * static_cast<double>(frames[29].step + frames[30].step);
  const MotionFrame m = track.sample(mid);
  EXPECT_NEAR(m.q[0][2], 0.5 * (frames[29].q[0][2] + frames[30].q[0][2]), 1e-5);
  EXPECT_NEAR(m.blocks[1].p_W.x(), 0.5 * (frames[29].blocks[1].p_W.x() + frames[30].blocks[1].p_W.x()), 1e-5);
  // before the first and after the last frame: clamped
  EXPECT_NEAR(track.sample(-5).q[0][2], frames.front().q[0][2], 1e-5);
  EXPECT_NEAR(track.sample(1e9).q[0][2], frames.back().q[0][2], 1e-5);
  EXPECT_THROW(MotionTrack({}).sample(0), MotionError);
}

GameOptions recorded(const std::string& path) {
  GameOptions o;
  o.levels = 6;
  o.seed = 91;
  o.record_path = path;
  return o;
}

TEST(Motion, AGameRecordsItsMotionAtThirtyFramesASecond) {
  const std::string path = temp_path("game");
  {
    Game g(default_arm_model(), default_scene_def(), recorded(path));
    ASSERT_FALSE(g.select(7));
    for (int i = 0; i < 1000; ++i) g.step();  // 2 s
    g.close_session();
  }
  const Session s = read_session(path);
  EXPECT_EQ(s.header.format, 2);
  ASSERT_TRUE(s.header.motion);
  ASSERT_EQ(s.motion.size(), 3u);  // 30 + 30 + the last (flushed at close)
  const MotionTrack track(s.motion);
  EXPECT_EQ(track.first_step(), 1u);
  EXPECT_EQ(track.last_step(), motion_frame_step(60, 30, 0.002));  // frames 0..60 within 1000 steps
  int frames = 0;
  for (const MotionChunk& c : s.motion) {
    const auto fs = decode_motion_chunk(c);
    for (size_t k = 0; k < fs.size(); ++k, ++frames) {
      EXPECT_EQ(fs[k].step, motion_frame_step(frames, 30, 0.002));
      EXPECT_EQ(fs[k].blocks.size(), 18u);
    }
  }
  EXPECT_EQ(frames, 61);
  // the motion is the simulation's: the replay reaches the same joints
  const ArmModel& model = default_arm_model();
  JointVector replayed;
  const uint64_t probe = motion_frame_step(45, 30, 0.002);
  replay_session(s, model, default_scene_def(), [&](const Game& g) {
    if (g.world().step_count() == probe) replayed = g.world().joint_state(ArmId::kPusher).q;
  });
  EXPECT_LE((track.sample(static_cast<double>(probe)).q[0] - replayed).cwiseAbs().maxCoeff(), 1e-5);
  std::filesystem::remove(path);
}

TEST(Motion, AnUnwritableSessionLeavesTheGameUnrecordedWithTheReason) {
  Game g(default_arm_model(), default_scene_def(), recorded("/dev/full"));  // every write: no space left
  EXPECT_FALSE(g.recording());
  EXPECT_NE(g.recording_error().find("/dev/full"), std::string::npos) << g.recording_error();
  EXPECT_NE(g.recording_error().find("not recorded"), std::string::npos) << g.recording_error();
  ASSERT_FALSE(g.select(7));
  for (int i = 0; i < 200; ++i) g.step();
  EXPECT_EQ(g.world().step_count(), 200u);
}

TEST(Motion, ADiskThatFillsUpMidGameStopsTheRecordingNotTheGame) {
  // the file may grow to 20 kB, as on a disk that fills up: the write past
  // that fails (EFBIG), the recording stops, the game goes on, and the file
  // holds everything before, readable as a cut session
  const std::string path = temp_path("full");
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  rlimit small = old;
  small.rlim_cur = 20'000;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  uint64_t steps = 0;
  std::string error;
  {
    Game g(default_arm_model(), default_scene_def(), recorded(path));
    ASSERT_TRUE(g.recording());
    ASSERT_FALSE(g.select(7));
    for (int i = 0; i < 15000 && g.recording(); ++i) g.step();
    EXPECT_FALSE(g.recording());
    error = g.recording_error();
    for (int i = 0; i < 500; ++i) g.step();  // and on, unrecorded
    steps = g.world().step_count();
    g.close_session();  // nothing to close: no throw
  }
  setrlimit(RLIMIT_FSIZE, &old);
  EXPECT_NE(error.find("write failed"), std::string::npos) << error;
  EXPECT_NE(error.find("goes on unrecorded"), std::string::npos) << error;
  EXPECT_GT(steps, 500u);
  const Session s = read_session(path, /*allow_truncated=*/true);
  EXPECT_FALSE(s.complete);
  EXPECT_FALSE(s.motion.empty());
  EXPECT_NO_THROW(MotionTrack(s.motion).sample(static_cast<double>(s.motion.back().to_step)));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace jenga::game
