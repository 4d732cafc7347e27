#include "web/session_export.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <iterator>
#include <vector>

#include "engine/imaging/png_codec.h"
#include "engine/video/video_reader.h"
#include "tests/export/fixture.h"

namespace jenga::web {
namespace {

using test::TempDir;

// x264 at crf 18 and 4:2:0 chroma on a 160x96 picture of thin edges: measured
// 2.3 levels of 255 on average against the direct render of the same step,
// 7.6 against the render 0.4 s earlier (the arms moved); a flipped frame or a
// wrong colour matrix is far more
constexpr double kVideoTolerance = 3.0;
// the PNG path writes the renderer's pixels as they are
constexpr double kPngTolerance = 0.0;

ExportOptions small() {
  ExportOptions o;
  o.width = 160;
  o.height = 96;
  o.fps = 10;
  o.crf = 18;
  return o;
}

class SessionExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    test::record_fixture(dir_->file("fixture.jsonl"));
    session_ = new game::Session(game::read_session(dir_->file("fixture.jsonl")));
  }
  static void TearDownTestSuite() {
    delete session_;
    delete dir_;
  }
  // the direct render of the replayed state after `step`, as the export draws it
  static Image direct_render(uint64_t step, const ExportOptions& o) {
    Renderer renderer(o.render);
    const Camera camera = orbit_camera(o.view, o.width, o.height);
    Image out;
    game::replay_session(
        *session_, default_arm_model(), default_scene_def(), [&](const game::Game& g) {
          if (g.world().step_count() == step)
            out = renderer.render(build_scene(
                export_scene_input(g, default_scene_def(), default_arm_model(), camera)));
        });
    return out;
  }
  static TempDir* dir_;
  static game::Session* session_;
};
TempDir* SessionExport::dir_ = nullptr;
game::Session* SessionExport::session_ = nullptr;

TEST_F(SessionExport, AShortSessionBecomesAnH264Mp4OfTheRightLength) {
  TempDir out;
  const ExportResult r = export_session(*session_, default_arm_model(), default_scene_def(),
                                        out.file("a.mp4"), small());
  EXPECT_TRUE(r.replay.ok);
  EXPECT_EQ(r.plan.source, ExportSource::kMotion);  // drawn from the recorded motion
  EXPECT_EQ(r.replay.steps, 0u);                     // no physics ran
  EXPECT_EQ(r.encoder, "libx264");
  EXPECT_EQ(r.plan.end_step, static_cast<uint64_t>(test::kFixtureSteps));
  EXPECT_EQ(r.frames, 12);  // 1.2 s at 10 fps
  const VideoInfo info = probe_video(out.file("a.mp4"));
  EXPECT_EQ(info.codec, "h264");
  EXPECT_EQ(info.width, 160);
  EXPECT_EQ(info.height, 96);
  EXPECT_EQ(info.frames, 12);
  EXPECT_NEAR(info.duration_s, 1.2, 1e-9);
  EXPECT_EQ(out.names(), std::vector<std::string>{"a.mp4"});  // no .part left
}

TEST_F(SessionExport, DecodedFrameMatchesADirectRenderOfTheSameStep) {
  TempDir out;
  const ExportOptions o = small();
  const ExportResult r =
      export_session(*session_, default_arm_model(), default_scene_def(), out.file("b.mp4"), o);
  const int64_t k = 9;
  const Image decoded = decode_video_frame(out.file("b.mp4"), k);
  const Image same = direct_render(r.plan.step_of(k), o);
  const Image earlier = direct_render(r.plan.step_of(k - 4), o);
  ASSERT_EQ(decoded.width, same.width);
  const double d_same = test::mean_abs_diff(decoded, same);
  const double d_earlier = test::mean_abs_diff(decoded, earlier);
  std::cout << "mean abs diff: same step " << d_same << ", 0.4 s earlier " << d_earlier << "\n";
  EXPECT_LT(d_same, kVideoTolerance);
  // the comparison can tell 0.4 s apart: the arms moved
  EXPECT_GT(d_earlier, d_same * 1.5) << "same " << d_same << ", 0.4 s earlier " << d_earlier;
}

TEST_F(SessionExport, FromAndToCutTheVideo) {
  TempDir out;
  ExportOptions o = small();
  o.from_s = 0.4;
  o.to_s = 1.0;
  const ExportResult r =
      export_session(*session_, default_arm_model(), default_scene_def(), out.file("c.mp4"), o);
  EXPECT_EQ(r.frames, 6);
  EXPECT_EQ(r.plan.step_of(0), 200u);
  EXPECT_EQ(r.plan.step_of(5), 450u);
  const VideoInfo info = probe_video(out.file("c.mp4"));
  EXPECT_EQ(info.frames, 6);
  EXPECT_NEAR(info.duration_s, 0.6, 1e-9);
}

// two render workers take the frames in turn; each frame is the exact
// picture of its step whichever worker drew it, and the writer gets them in
// order: every decoded frame matches the one-worker export's, far closer than
// neighbouring frames match each other (a frame out of order would show).
// Byte for byte: x264 once read memory it had not written at widths that are
// not a multiple of 128 px (engine/video/mp4_writer.h), so that two exports in
// one process could differ; every export of a session is now the same file.
std::vector<char> bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
TEST_F(SessionExport, TwoRenderWorkersWriteTheOneWorkerFramesInOrder) {
  TempDir out;
  ExportOptions o = small();
  o.render_workers = 1;
  export_session(*session_, default_arm_model(), default_scene_def(), out.file("one.mp4"), o);
  o.render_workers = 2;
  const ExportResult r =
      export_session(*session_, default_arm_model(), default_scene_def(), out.file("two.mp4"), o);
  ASSERT_GT(r.frames, 10);
  ASSERT_EQ(probe_video(out.file("two.mp4")).frames, r.frames);
  EXPECT_TRUE(bytes_of(out.file("one.mp4")) == bytes_of(out.file("two.mp4")));
  double moved = 0.0;  // the largest change from one frame to the next
  Image previous;
  for (int64_t k = 0; k < r.frames; ++k) {
    const Image one = decode_video_frame(out.file("one.mp4"), k);
    if (k > 0) moved = std::max(moved, test::mean_abs_diff(one, previous));
    previous = one;
  }
  EXPECT_GT(moved, 1.0);  // the arms move: a swapped frame would be caught
}

TEST_F(SessionExport, ExportsOfOneSessionInOneProcessAreTheSameFile) {
  TempDir out;
  for (const ExportSource source : {ExportSource::kMotion, ExportSource::kReplay}) {
    ExportOptions o = small();
    o.source = source;
    o.width = 176;  // 11 macroblocks a row: the width x264 once got wrong
    std::vector<char> first;
    for (int k = 0; k < 3; ++k) {
      const std::string path = out.file(std::string(to_string(source)) + std::to_string(k) + ".mp4");
      export_session(*session_, default_arm_model(), default_scene_def(), path, o);
      if (k == 0) first = bytes_of(path);
      else EXPECT_TRUE(bytes_of(path) == first) << to_string(source) << " export " << k;
    }
    EXPECT_GT(first.size(), 1000u);
  }
}

TEST_F(SessionExport, PngFramesAreTheRendererPixelsOfEachStep) {
  TempDir out;
  ExportOptions o = small();
  o.frames_dir = out.file("frames");
  o.from_s = 0.8;
  o.source = ExportSource::kReplay;  // the replayed world's pixels, exactly
  const ExportResult r = export_session(*session_, default_arm_model(), default_scene_def(), "", o);
  EXPECT_EQ(r.encoder, "png");
  ASSERT_EQ(r.frames, 4);
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(o.frames_dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"frame_000000.png", "frame_000001.png",
                                             "frame_000002.png", "frame_000003.png"}));
  const Image png = read_png(o.frames_dir + "/frame_000002.png");
  EXPECT_LE(test::mean_abs_diff(png, direct_render(r.plan.step_of(2), o)), kPngTolerance);
}

TEST_F(SessionExport, ReplayedExportsCheckEveryHashAndDrawTheReplayedPixels) {
  TempDir out;
  ExportOptions o = small();
  o.source = ExportSource::kReplay;
  const ExportResult r = export_session(*session_, default_arm_model(), default_scene_def(),
                                        out.file("a.mp4"), o);
  EXPECT_EQ(r.plan.source, ExportSource::kReplay);
  EXPECT_GE(r.replay.hashes_checked, 6);  // the hashes were checked, as by jenga replay
  EXPECT_EQ(r.frames, 12);
  o.frames_dir = out.file("frames");
  o.from_s = 0.8;
  const ExportResult p = export_session(*session_, default_arm_model(), default_scene_def(), "", o);
  ASSERT_EQ(p.frames, 4);
  const Image png = read_png(o.frames_dir + "/frame_000002.png");
  EXPECT_EQ(test::mean_abs_diff(png, direct_render(p.plan.step_of(2), o)), 0.0);  // exact
}

TEST_F(SessionExport, MotionFramesMatchTheSimulatedStateWithinTheQuantization) {
  // the recorded motion drawn at a recorded frame's step looks like the
  // simulated state there (positions to 10 um, joints to 10 urad), and
  // unlike the state 0.2 s earlier or later
  TempDir out;
  ExportOptions o = small();
  o.width = 320;
  o.height = 192;
  o.fps = 30;
  o.frames_dir = out.file("frames");
  o.from_s = 0.6;
  o.to_s = 0.7;
  const ExportResult r = export_session(*session_, default_arm_model(), default_scene_def(), "", o);
  ASSERT_EQ(r.frames, 3);
  const Image png = read_png(o.frames_dir + "/frame_000001.png");
  const uint64_t n = r.plan.step_of(1);
  const double same = test::mean_abs_diff(png, direct_render(n, o));
  const double earlier = test::mean_abs_diff(png, direct_render(n - 100, o));
  const double later = test::mean_abs_diff(png, direct_render(n + 100, o));
  EXPECT_LT(same, 0.5);
  EXPECT_GT(earlier, 2 * same);
  EXPECT_GT(later, 2 * same);
}

TEST_F(SessionExport, AFormatOneSessionIsReplayedAndAMotionOnlyExportOfItRefused) {
  TempDir out;
  game::Session v1 = *session_;
  v1.header.format = 1;
  v1.header.motion.reset();
  v1.motion.clear();
  ExportOptions o = small();
  const ExportResult r = export_session(v1, default_arm_model(), default_scene_def(), out.file("a.mp4"), o);
  EXPECT_EQ(r.plan.source, ExportSource::kReplay);
  EXPECT_GE(r.replay.hashes_checked, 6);
  // a format-1 session that this build's physics no longer reaches: the
  // refusal names the build that recorded it
  game::Session diverged = v1;
  diverged.header.build = "0123456789ab gcc 11.0";
  for (game::SessionEntry& e : diverged.entries)
    if (e.type == game::EntryType::kHash && e.step == 300) e.hash ^= 1;
  try {
    export_session(diverged, default_arm_model(), default_scene_def(), out.file("c.mp4"), o);
    FAIL() << "exported a format-1 session whose replay diverges";
  } catch (const ExportError& e) {
    EXPECT_EQ(e.kind(), ExportError::Kind::kMismatch);
    const std::string what = e.what();
    EXPECT_NE(what.find("recorded by 0123456789ab gcc 11.0"), std::string::npos) << what;
    EXPECT_NE(what.find("diverges at step 300"), std::string::npos) << what;
    EXPECT_NE(what.find("holds no recorded motion"), std::string::npos) << what;
  }
  o.source = ExportSource::kMotion;
  try {
    export_session(v1, default_arm_model(), default_scene_def(), out.file("b.mp4"), o);
    FAIL() << "a motion export of a session without motion";
  } catch (const ExportError& e) {
    EXPECT_EQ(e.kind(), ExportError::Kind::kBadInput);
    EXPECT_NE(std::string(e.what()).find("no recorded motion"), std::string::npos) << e.what();
  }
}

TEST_F(SessionExport, ACorruptedMotionChunkIsRefusedNamingItsLine) {
  TempDir out;
  game::Session bad = *session_;
  ASSERT_GE(bad.motion.size(), 2u);
  std::string& data = bad.motion[0].data;
  data[data.size() / 2] = data[data.size() / 2] == 'A' ? 'B' : 'A';  // a flipped byte inside the deflate stream
  game::Session cut = *session_;
  cut.motion[1].data.resize(cut.motion[1].data.size() / 2 / 4 * 4);  // half a chunk
  for (const game::Session* s : {&bad, &cut}) {
    try {
      export_session(*s, default_arm_model(), default_scene_def(), out.file("c.mp4"), small());
      FAIL() << "exported a session whose motion is damaged";
    } catch (const ExportError& e) {
      EXPECT_EQ(e.kind(), ExportError::Kind::kBadInput);
      const size_t line = s == &bad ? bad.motion[0].line : cut.motion[1].line;
      EXPECT_NE(std::string(e.what()).find("motion at line " + std::to_string(line)), std::string::npos)
          << e.what();
    }
  }
  EXPECT_TRUE(out.names().empty());
}

// each impossible option is refused before anything is written, naming it
TEST_F(SessionExport, ImpossibleOptionsAreRefusedNamingTheOption) {
  TempDir out;
  auto refused = [&](ExportOptions o, const std::string& field, std::string path = "") {
    if (path.empty()) path = out.file("x.mp4");
    try {
      export_session(*session_, default_arm_model(), default_scene_def(), path, o);
      ADD_FAILURE() << "accepted: " << field;
    } catch (const ExportError& e) {
      EXPECT_EQ(e.kind(), ExportError::Kind::kBadInput) << e.what();
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  ExportOptions o = small();
  o.width = 161;
  refused(o, "size");  // odd side for 4:2:0
  o = small();
  o.height = 8;
  refused(o, "size");
  o = small();
  o.width = 100000;
  refused(o, "size");
  o = small();
  o.fps = 0;
  refused(o, "fps");
  o = small();
  o.render_workers = 0;
  refused(o, "render_workers");
  o = small();
  o.fps = 1000;
  refused(o, "fps");
  o = small();
  o.view.distance = -1;
  refused(o, "camera");
  o = small();
  o.from_s = 1.0;
  o.to_s = 0.5;
  refused(o, "from");
  o = small();
  o.to_s = 5.0;
  refused(o, "to");
  o = small();
  o.from_s = -1;
  refused(o, "from");
  refused(small(), "out", out.file("x.avi"));
  refused(small(), "out", out.file("no/such/dir/x.mp4"));
  refused(small(), "out", out.path.string() + "/");
  EXPECT_TRUE(out.names().empty());
}

TEST_F(SessionExport, AHashMismatchFailsAndLeavesNoFile) {
  TempDir out;
  game::Session tampered = *session_;
  int seen = 0;
  for (game::SessionEntry& e : tampered.entries)
    if (e.type == game::EntryType::kHash && ++seen == 4) e.hash ^= 1;
  try {
    ExportOptions o = small();
    o.source = ExportSource::kReplay;
    export_session(tampered, default_arm_model(), default_scene_def(), out.file("d.mp4"), o);
    FAIL() << "exported a session whose hash differs";
  } catch (const ExportError& e) {
    EXPECT_EQ(e.kind(), ExportError::Kind::kMismatch);
    EXPECT_NE(std::string(e.what()).find("hash differs"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("recorded by " + tampered.header.build), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("still viewable and exportable"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(out.names().empty());  // neither d.mp4 nor d.mp4.part
  // drawn from its recorded motion the same session exports whole
  const ExportResult r =
      export_session(tampered, default_arm_model(), default_scene_def(), out.file("e.mp4"), small());
  EXPECT_EQ(r.frames, 12);
}

TEST_F(SessionExport, CancellingFromProgressLeavesNoFile) {
  TempDir out;
  int64_t last = 0;
  try {
    export_session(*session_, default_arm_model(), default_scene_def(), out.file("e.mp4"), small(),
                   [&](const ExportProgress& p) {
                     EXPECT_EQ(p.frames_total, 12);
                     EXPECT_EQ(p.frames_done, last + 1);
                     last = p.frames_done;
                     return p.frames_done < 3;
                   });
    FAIL();
  } catch (const ExportError& e) {
    EXPECT_EQ(e.kind(), ExportError::Kind::kCancelled);
  }
  EXPECT_EQ(last, 3);
  EXPECT_TRUE(out.names().empty());
}

}  // namespace
}  // namespace jenga::web
