#include "engine/video/mp4_writer.h"

#include <gtest/gtest.h>

#if defined(__GLIBC__)
#include <malloc.h>  // mallopt(M_PERTURB)
#endif

#include <fstream>
#include <iterator>

#include "engine/video/video_reader.h"
#include "tests/engine/video/test_frames.h"

namespace jenga {
namespace {

using test::TempDir;
using test::test_frame;

// x264 at crf 18 on a smooth gradient: a few levels of 255 a channel on
// average; a wrong colour matrix, a flipped or shifted frame is 20 or more
constexpr double kCodingTolerance = 4.0;

std::vector<char> bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

VideoOptions small(int fps = 25) {
  VideoOptions o;
  o.width = 96;
  o.height = 64;
  o.fps = fps;
  o.crf = 18;
  return o;
}

TEST(Mp4Writer, WritesH264WithTheFramesSizeAndDurationAsked) {
  TempDir dir;
  const std::string path = dir.file("a.mp4");
  Mp4Writer w(path, small(25));
  EXPECT_EQ(w.encoder_name(), "libx264");
  for (int k = 0; k < 20; ++k) w.write(test_frame(96, 64, k));
  w.finish();
  EXPECT_EQ(w.frames_written(), 20);
  const VideoInfo info = probe_video(path);
  EXPECT_EQ(info.codec, "h264");
  EXPECT_NE(info.container.find("mp4"), std::string::npos);
  EXPECT_EQ(info.pixel_format, "yuv420p");
  EXPECT_EQ(info.width, 96);
  EXPECT_EQ(info.height, 64);
  EXPECT_EQ(info.frames, 20);
  EXPECT_NEAR(info.fps, 25.0, 1e-9);
  EXPECT_NEAR(info.duration_s, 20 / 25.0, 1e-9);
}

TEST(Mp4Writer, DecodedFramesMatchWhatWasWritten) {
  TempDir dir;
  const std::string path = dir.file("b.mp4");
  Mp4Writer w(path, small());
  for (int k = 0; k < 10; ++k) w.write(test_frame(96, 64, k));
  w.finish();
  for (int k : {0, 4, 9}) {
    const Image decoded = decode_video_frame(path, k);
    ASSERT_EQ(decoded.width, 96);
    EXPECT_LT(test::mean_abs_diff(decoded, test_frame(96, 64, k)), kCodingTolerance)
        << "frame " << k;
    // the neighbour differs by the moved square: the comparison can tell frames apart
    const int other = k >= 4 ? k - 4 : 9;
    EXPECT_GT(test::mean_abs_diff(decoded, test_frame(96, 64, other)), 2.0);
  }
}

TEST(Mp4Writer, RgbaBottomUpIsTheSamePictureAsRgbTopDown) {
  TempDir dir;
  for (const PixelLayout layout : {PixelLayout::kRgbTopDown, PixelLayout::kRgbaBottomUp}) {
    const std::string path = dir.file(layout == PixelLayout::kRgbTopDown ? "rgb.mp4" : "rgba.mp4");
    Mp4Writer w(path, small());
    for (int k = 0; k < 5; ++k) {
      const Image f = test_frame(96, 64, k);
      if (layout == PixelLayout::kRgbTopDown)
        w.write(f.rgb.data(), layout);
      else
        w.write(test::to_rgba_bottom_up(f).data(), layout);
    }
    w.finish();
  }
  // same pixels in, same YUV to the encoder, the same file out
  EXPECT_EQ(bytes_of(dir.file("rgb.mp4")), bytes_of(dir.file("rgba.mp4")));
  EXPECT_LT(test::mean_abs_diff(decode_video_frame(dir.file("rgba.mp4"), 2), test_frame(96, 64, 2)),
            kCodingTolerance);
}

TEST(Mp4Writer, TheEncoderThreadChangesNothingInTheFile) {
  TempDir dir;
  for (const bool threaded : {false, true}) {
    VideoOptions o = small();
    o.threaded = threaded;
    o.queue_depth = 2;
    Mp4Writer w(dir.file(threaded ? "t.mp4" : "s.mp4"), o);
    for (int k = 0; k < 12; ++k) w.write(test_frame(96, 64, k));
    w.finish();
  }
  EXPECT_EQ(bytes_of(dir.file("s.mp4")), bytes_of(dir.file("t.mp4")));
}

// Reproducible exports: the same frames give the same file, also the second
// time in one process. What a later encoder finds in the memory it allocates
// is what earlier ones left there; glibc's M_PERTURB (MALLOC_PERTURB_ set from
// inside) fills each block malloc hands out with a byte of the test's choice,
// so a result that depends on uninitialised memory shows every time instead
// of now and then. 160 px is 10 macroblocks a row, where x264's AVX-512
// macroblock tree read past its arrays (the writer turns the tree off there);
// 256 px is 16, where the tree stays on.
TEST(Mp4Writer, TheSameFramesGiveTheSameBytesWhateverTheHeapHeld) {
  TempDir dir;
  for (const int width : {160, 256}) {
    VideoOptions o = small();
    o.width = width;
    o.height = 96;
    o.threaded = true;
    std::vector<std::vector<char>> files;
    for (const int perturb : {0, 0x11, 0xee, 0}) {
      const std::string path =
          dir.file(std::to_string(width) + "_" + std::to_string(files.size()) + ".mp4");
#if defined(__GLIBC__)
      mallopt(M_PERTURB, perturb);
#else
      (void)perturb;  // without glibc: the same frames written again
#endif
      {
        Mp4Writer w(path, o);
        for (int k = 0; k < 30; ++k) w.write(test_frame(width, 96, k % 20));
        w.finish();
      }
#if defined(__GLIBC__)
      mallopt(M_PERTURB, 0);
#endif
      files.push_back(bytes_of(path));
      ASSERT_FALSE(files.back().empty()) << path;
    }
    for (size_t k = 1; k < files.size(); ++k)
      EXPECT_TRUE(files[k] == files[0])
          << width << " px wide: write " << k << " (" << files[k].size()
          << " bytes) differs from write 0 (" << files[0].size() << " bytes)";
  }
}

TEST(Mp4Writer, RefusesImpossibleOptionsNamingTheField) {
  TempDir dir;
  auto refused = [&](VideoOptions o, const std::string& field) {
    try {
      Mp4Writer w(dir.file("x.mp4"), o);
      ADD_FAILURE() << "accepted " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  VideoOptions o = small();
  o.width = 97;
  refused(o, "width");
  o = small();
  o.height = 0;
  refused(o, "height");
  o = small();
  o.width = 100000;
  refused(o, "width");
  o = small();
  o.fps = 0;
  refused(o, "fps");
  o = small();
  o.fps = 1000;
  refused(o, "fps");
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.mp4")));
}

TEST(Mp4Writer, AnUnwritablePathIsAVideoErrorNamingIt) {
  TempDir dir;
  const std::string path = dir.file("no/such/dir/a.mp4");
  try {
    Mp4Writer w(path, small());
    FAIL() << "opened " << path;
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(Mp4Writer, AWrongFrameSizeIsRefused) {
  TempDir dir;
  Mp4Writer w(dir.file("c.mp4"), small());
  EXPECT_THROW(w.write(test_frame(64, 64, 0)), std::invalid_argument);
  w.write(test_frame(96, 64, 0));
  w.finish();
  EXPECT_EQ(probe_video(dir.file("c.mp4")).frames, 1);
  EXPECT_THROW(w.write(test_frame(96, 64, 1)), VideoError);  // after finish
}

}  // namespace
}  // namespace jenga
