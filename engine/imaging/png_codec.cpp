#include "engine/imaging/png_codec.h"

#include <png.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace jenga {

std::vector<uint8_t> encode_png(const Image& image) {
  if (image.empty()) throw std::invalid_argument("encode_png: empty image");
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  // first call sizes the buffer, the second writes it
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, image.rgb.data(), image.width * 3, nullptr))
    throw std::runtime_error(std::string("png_image_write_to_memory: ") + png.message);
  std::vector<uint8_t> out(size);
  if (!png_image_write_to_memory(&png, out.data(), &size, 0, image.rgb.data(), image.width * 3, nullptr))
    throw std::runtime_error(std::string("png_image_write_to_memory: ") + png.message);
  out.resize(size);
  return out;
}

Image decode_png(const std::vector<uint8_t>& bytes) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size()))
    throw std::runtime_error(std::string("png_image_begin_read_from_memory: ") + png.message);
  png.format = PNG_FORMAT_RGB;
  Image img;
  try {
    img = Image(static_cast<int>(png.width), static_cast<int>(png.height));
  } catch (...) {
    png_image_free(&png);
    throw;
  }
  if (!png_image_finish_read(&png, nullptr, img.rgb.data(), img.width * 3, nullptr))
    throw std::runtime_error(std::string("png_image_finish_read: ") + png.message);
  return img;
}

void write_file(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + path + " for writing");
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw std::runtime_error("cannot write " + path);
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + path);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

void write_png(const std::string& path, const Image& image) { write_file(path, encode_png(image)); }
Image read_png(const std::string& path) { return decode_png(read_file(path)); }

}  // namespace jenga
