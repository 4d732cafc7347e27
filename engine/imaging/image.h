// An RGB8 picture: rows top-down, 3 bytes a pixel, no padding. The one image
// type shared by the renderer, the encoders and the vision sensor.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace jenga {

struct Rgb8 {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, row 0 is the top row

  Image() = default;
  // throws std::invalid_argument on a negative or absurd size
  Image(int w, int h);

  bool empty() const { return width == 0 || height == 0; }
  Rgb8 at(int x, int y) const {
    const uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Rgb8 c) {
    uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  uint8_t* row(int y) { return &rgb[static_cast<size_t>(y) * width * 3]; }
  const uint8_t* row(int y) const { return &rgb[static_cast<size_t>(y) * width * 3]; }
};

// Rec. 709 luma of an sRGB-coded pixel, 0..255 (for tests and vision)
double luma(Rgb8 c);

// the largest side an Image accepts; guards allocations from user input
constexpr int kMaxImageSide = 8192;

}  // namespace jenga
