#include "engine/imaging/jpeg.h"

#include <turbojpeg.h>

#include <stdexcept>
#include <string>

namespace jenga {

namespace {

std::runtime_error tj_error(void* handle, const char* what) {
  return std::runtime_error(std::string(what) + ": " + tjGetErrorStr2(handle));
}

void check_options(const JpegOptions& o) {
  if (o.quality < 1 || o.quality > 100)
    throw std::invalid_argument("JpegOptions.quality: must be 1..100 (got " + std::to_string(o.quality) + ")");
}

}  // namespace

JpegEncoder::JpegEncoder() : handle_(tjInitCompress()) {
  if (handle_ == nullptr) throw std::runtime_error("tjInitCompress failed");
}

JpegEncoder::~JpegEncoder() { tjDestroy(handle_); }

const std::vector<uint8_t>& JpegEncoder::encode(const Image& image, const JpegOptions& options) {
  return encode_pixels(image.rgb.data(), image.width, image.height, 3, false, options);
}

const std::vector<uint8_t>& JpegEncoder::encode_pixels(const uint8_t* pixels, int width, int height, int channels,
                                                       bool bottom_up, const JpegOptions& options) {
  check_options(options);
  if (channels != 3 && channels != 4) throw std::invalid_argument("JpegEncoder: channels must be 3 or 4");
  if (width <= 0 || height <= 0) throw std::invalid_argument("JpegEncoder: empty image");
  const int subsamp = options.subsample_420 ? TJSAMP_420 : TJSAMP_444;
  // encode straight into our own buffer, sized for the worst case once
  const unsigned long bound = tjBufSize(width, height, subsamp);
  if (out_.size() < bound) out_.resize(bound);
  unsigned char* dst = out_.data();
  unsigned long size = bound;
  const int flags = TJFLAG_NOREALLOC | (bottom_up ? TJFLAG_BOTTOMUP : 0);
  if (tjCompress2(handle_, pixels, width, width * channels, height, channels == 3 ? TJPF_RGB : TJPF_RGBX, &dst, &size, subsamp, options.quality,
                  flags) != 0)
    throw tj_error(handle_, "tjCompress2");
  out_.resize(size);
  return out_;
}

std::vector<uint8_t> encode_jpeg(const Image& image, const JpegOptions& options) {
  JpegEncoder encoder;
  return encoder.encode(image, options);
}

Image decode_jpeg(const std::vector<uint8_t>& bytes) {
  tjhandle h = tjInitDecompress();
  if (h == nullptr) throw std::runtime_error("tjInitDecompress failed");
  int w = 0, hgt = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(h, bytes.data(), bytes.size(), &w, &hgt, &subsamp, &colorspace) != 0) {
    auto e = tj_error(h, "tjDecompressHeader3");
    tjDestroy(h);
    throw e;
  }
  Image img;
  try {
    img = Image(w, hgt);
  } catch (...) {
    tjDestroy(h);
    throw;
  }
  if (tjDecompress2(h, bytes.data(), bytes.size(), img.rgb.data(), w, w * 3, hgt, TJPF_RGB, 0) != 0) {
    auto e = tj_error(h, "tjDecompress2");
    tjDestroy(h);
    throw e;
  }
  tjDestroy(h);
  return img;
}

}  // namespace jenga
