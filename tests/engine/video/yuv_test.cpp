#include "engine/video/yuv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace jenga {
namespace {

// the fixed-point pass against BT.709 limited range in double precision:
// rounding of 16-bit coefficients is well under a level
constexpr double kLevelTol = 0.51;

double y709(double r, double g, double b) { return 16.0 + 219.0 / 255.0 * (0.2126 * r + 0.7152 * g + 0.0722 * b); }
double cb709(double r, double g, double b) {
  return 128.0 + 224.0 / 255.0 * (b - (0.2126 * r + 0.7152 * g + 0.0722 * b)) / 1.8556;
}
double cr709(double r, double g, double b) {
  return 128.0 + 224.0 / 255.0 * (r - (0.2126 * r + 0.7152 * g + 0.0722 * b)) / 1.5748;
}

// a picture whose every pixel differs: (x, y) -> an RGB triple
uint8_t channel(int x, int y, int c) { return static_cast<uint8_t>((x * 37 + y * 91 + c * 53 + x * y) % 256); }

struct Planes {
  int w, h;
  std::vector<uint8_t> y, u, v;
  Planes(int w_, int h_) : w(w_), h(h_), y(w_ * h_), u(w_ * h_ / 4), v(w_ * h_ / 4) {}
  YuvPlanes view() { return {y.data(), u.data(), v.data(), w, w / 2, w / 2}; }
};

TEST(Yuv, MatchesBt709LimitedRange) {
  const int w = 16, h = 8;
  std::vector<uint8_t> rgb(w * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) rgb[(y * w + x) * 3 + c] = channel(x, y, c);
  Planes p(w, h);
  rgb_to_yuv420(rgb.data(), w, h, 3, false, p.view());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      EXPECT_NEAR(p.y[y * w + x], y709(channel(x, y, 0), channel(x, y, 1), channel(x, y, 2)), kLevelTol) << x << "," << y;
  for (int y = 0; y < h / 2; ++y)
    for (int x = 0; x < w / 2; ++x) {
      double r = 0, g = 0, b = 0;  // the 2x2 block's mean
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          r += 0.25 * channel(2 * x + dx, 2 * y + dy, 0);
          g += 0.25 * channel(2 * x + dx, 2 * y + dy, 1);
          b += 0.25 * channel(2 * x + dx, 2 * y + dy, 2);
        }
      EXPECT_NEAR(p.u[y * w / 2 + x], cb709(r, g, b), kLevelTol) << x << "," << y;
      EXPECT_NEAR(p.v[y * w / 2 + x], cr709(r, g, b), kLevelTol) << x << "," << y;
    }
}

TEST(Yuv, ExtremesStayInTheLimitedRange) {
  const uint8_t px[] = {0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 0, 255};  // 2x2: black, white / red, blue
  Planes p(2, 2);
  rgb_to_yuv420(px, 2, 2, 3, false, p.view());
  EXPECT_EQ(p.y[0], 16);
  EXPECT_EQ(p.y[1], 235);
  Planes red(2, 2), blue(2, 2);
  const uint8_t r4[] = {255, 0, 0, 255, 0, 0, 255, 0, 0, 255, 0, 0};
  const uint8_t b4[] = {0, 0, 255, 0, 0, 255, 0, 0, 255, 0, 0, 255};
  rgb_to_yuv420(r4, 2, 2, 3, false, red.view());
  rgb_to_yuv420(b4, 2, 2, 3, false, blue.view());
  EXPECT_EQ(red.v[0], 240);   // Cr of pure red is the top of the range
  EXPECT_EQ(blue.u[0], 240);  // Cb of pure blue
}

TEST(Yuv, RgbaBottomUpIsTheSamePictureAsRgbTopDown) {
  const int w = 8, h = 6;
  std::vector<uint8_t> rgb(w * h * 3), rgba(w * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        rgb[(y * w + x) * 3 + c] = channel(x, y, c);
        rgba[((h - 1 - y) * w + x) * 4 + c] = channel(x, y, c);  // row 0 is the bottom
        rgba[((h - 1 - y) * w + x) * 4 + 3] = 7;                 // ignored
      }
  Planes a(w, h), b(w, h);
  rgb_to_yuv420(rgb.data(), w, h, 3, false, a.view());
  rgb_to_yuv420(rgba.data(), w, h, 4, true, b.view());
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.v, b.v);
}

// the RGBA path (vectorised, the renderer's read-back) against the RGB one
// at widths that leave every remainder after whole vector steps, both row orders
TEST(Yuv, RgbaMatchesRgbAtAnyWidth) {
  for (const int w : {2, 14, 30, 64, 70, 1282}) {
    const int h = 4;
    for (const bool bottom_up : {false, true}) {
      std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3), rgba(static_cast<size_t>(w) * h * 4);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const int row = bottom_up ? h - 1 - y : y;
          for (int c = 0; c < 3; ++c) {
            rgb[(static_cast<size_t>(y) * w + x) * 3 + c] = channel(x, y, c);
            rgba[(static_cast<size_t>(row) * w + x) * 4 + c] = channel(x, y, c);
          }
          rgba[(static_cast<size_t>(row) * w + x) * 4 + 3] = static_cast<uint8_t>(x);  // ignored
        }
      Planes a(w, h), b(w, h);
      rgb_to_yuv420(rgb.data(), w, h, 3, false, a.view());
      rgb_to_yuv420(rgba.data(), w, h, 4, bottom_up, b.view());
      EXPECT_EQ(a.y, b.y) << w << (bottom_up ? " bottom-up" : " top-down");
      EXPECT_EQ(a.u, b.u) << w << (bottom_up ? " bottom-up" : " top-down");
      EXPECT_EQ(a.v, b.v) << w << (bottom_up ? " bottom-up" : " top-down");
    }
  }
}

}  // namespace
}  // namespace jenga
