// Reading a video back through libavformat / libavcodec: what a player sees
// (container, codec, size, frame count, duration) and single decoded frames.
// Used by the tests and the benchmark to check what the writer made.
#pragma once

#include <cstdint>
#include <string>

#include "engine/imaging/image.h"
#include "engine/video/mp4_writer.h"

namespace jenga {

struct VideoInfo {
  std::string container;     // libavformat's name, e.g. "mov,mp4,m4a,3gp,3g2,mj2"
  std::string codec;         // e.g. "h264"
  std::string pixel_format;  // e.g. "yuv420p"
  int width = 0;
  int height = 0;
  double fps = 0;         // the stream's average frame rate
  int64_t frames = 0;     // video packets demuxed (one per frame for H.264 in MP4)
  double duration_s = 0;  // the video stream's duration
};

// throws VideoError naming the file when it cannot be opened or has no video
VideoInfo probe_video(const std::string& path);

// decodes frame `index` (0-based, in presentation order) to RGB, converting
// with the BT.709 matrix the writer tags; throws VideoError past the end
Image decode_video_frame(const std::string& path, int64_t index);

}  // namespace jenga
