#include "engine/video/video_reader.h"

#include <gtest/gtest.h>

#include <fstream>

#include "tests/engine/video/test_frames.h"

namespace jenga {
namespace {

using test::TempDir;
using test::test_frame;

TEST(VideoReader, MissingFileIsAVideoErrorNamingIt) {
  TempDir dir;
  const std::string path = dir.file("missing.mp4");
  try {
    probe_video(path);
    FAIL();
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  EXPECT_THROW(decode_video_frame(path, 0), VideoError);
}

TEST(VideoReader, GarbageIsAVideoError) {
  TempDir dir;
  const std::string path = dir.file("garbage.mp4");
  std::ofstream(path) << "this is not a video at all";
  EXPECT_THROW(probe_video(path), VideoError);
}

TEST(VideoReader, DecodesFramesInPresentationOrderAndStopsAtTheEnd) {
  TempDir dir;
  const std::string path = dir.file("v.mp4");
  VideoOptions o;
  o.width = 64;
  o.height = 64;
  o.fps = 10;
  o.crf = 18;
  {
    Mp4Writer w(path, o);
    for (int k = 0; k < 8; ++k) w.write(test_frame(64, 64, k));
    w.finish();
  }
  // each decoded frame is nearest to the frame written at the same index
  for (int k = 0; k < 8; ++k) {
    const Image d = decode_video_frame(path, k);
    int best = -1;
    double best_diff = 1e9;
    for (int j = 0; j < 8; ++j) {
      const double diff = test::mean_abs_diff(d, test_frame(64, 64, j));
      if (diff < best_diff) best_diff = diff, best = j;
    }
    EXPECT_EQ(best, k);
  }
  EXPECT_THROW(decode_video_frame(path, 8), VideoError);
  EXPECT_THROW(decode_video_frame(path, -1), std::invalid_argument);
}

}  // namespace
}  // namespace jenga
