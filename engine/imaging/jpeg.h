// JPEG encoding through libjpeg-turbo's TurboJPEG API (tjCompress2), the
// stream's format. A JpegEncoder keeps its TurboJPEG handle and output buffer
// between frames, so the render thread encodes without allocating.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/imaging/image.h"

namespace jenga {

struct JpegOptions {
  int quality = 80;        // 1..100; 80 is what the stream uses (DESIGN.md)
  bool subsample_420 = true;  // chroma 4:2:0: a third smaller, invisible on this scene
};

class JpegEncoder {
 public:
  JpegEncoder();
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  // encodes `image` (rows top-down); throws std::runtime_error on failure
  const std::vector<uint8_t>& encode(const Image& image, const JpegOptions& options = {});
  // encodes raw rows of 3 (RGB) or 4 (RGBX, the 4th byte ignored) bytes a
  // pixel; bottom_up says row 0 is the bottom one (GL's order). Taking the
  // renderer's RGBA read-back as it is spares a conversion and a flip.
  const std::vector<uint8_t>& encode_pixels(const uint8_t* pixels, int width, int height, int channels,
                                            bool bottom_up, const JpegOptions& options = {});

 private:
  void* handle_ = nullptr;  // tjhandle
  std::vector<uint8_t> out_;
};

// one-shot helpers
std::vector<uint8_t> encode_jpeg(const Image& image, const JpegOptions& options = {});
// decodes to RGB8 (for tests); throws std::runtime_error
Image decode_jpeg(const std::vector<uint8_t>& bytes);

}  // namespace jenga
