// H.264 in MP4 through FFmpeg's libraries (libavcodec's libx264, libavformat's
// mp4 muxer), so any player and any browser opens the file: yuv420p, BT.709
// tags, the index up front (+faststart). RGB -> YUV 4:2:0 is our own
// fixed-point pass (yuv.h), a little cheaper than libswscale's.
//
// The writer can encode on a thread of its own: write() then converts the
// frame straight into one of a few YUV frames and queues it, so the caller
// renders frame k+1 while frame k is encoded (llvmpipe and x264 share the
// machine's cores).
//
// Reproducible: the same frames and options give the same bytes, in one
// process or in two (no creation time, no library version in the file; x264's
// macroblock tree off where it would read uninitialised memory, see the .cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "engine/imaging/image.h"

namespace jenga {

// anything the encoder or the muxer refused, with FFmpeg's words
class VideoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// the frame rates and sizes a writer accepts (H.264 4:2:0 wants even sides)
constexpr int kMinVideoSide = 16;
constexpr int kMaxVideoSide = 4096;
constexpr int kMinVideoFps = 1;
constexpr int kMaxVideoFps = 120;

struct VideoOptions {
  int width = 1280;                 // pixels, even
  int height = 720;                 // pixels, even
  int fps = 30;                     // frames a second; frame k is shown at k / fps s
  int crf = 23;                     // x264's constant rate factor: 0 lossless .. 51 worst
  std::string preset = "veryfast";  // x264 speed/size trade-off
  int threads = 0;                  // encoder threads, 0: FFmpeg's choice for the machine
  bool threaded = true;             // convert and encode on the writer's own thread
  int queue_depth = 3;              // converted frames waiting for the encoder thread at most

  // throws std::invalid_argument naming the field
  void validate() const;
};

// the pixel layouts write() takes
enum class PixelLayout {
  kRgbTopDown,    // an Image's rows
  kRgbaBottomUp,  // the renderer's read-back (FrameView)
};

class Mp4Writer {
 public:
  // opens `path` (written as is: the caller picks a temporary name) and the
  // encoder; throws std::invalid_argument for bad options, VideoError when the
  // file cannot be created or the encoder refuses
  Mp4Writer(const std::string& path, const VideoOptions& options);
  ~Mp4Writer();  // without finish(): stops the encoder, the file is incomplete
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  // appends one frame of options.width x options.height pixels; throws
  // VideoError (also for an error the encoder thread met earlier)
  void write(const uint8_t* pixels, PixelLayout layout);
  void write(const Image& image);
  // flushes the encoder and writes the index; the file is complete after it
  void finish();

  int64_t frames_written() const;  // frames handed to write()
  const VideoOptions& options() const;
  std::string encoder_name() const;  // e.g. "libx264"

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace jenga
