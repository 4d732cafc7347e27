#include "engine/imaging/jpeg.h"

#include <gtest/gtest.h>

#include "tests/engine/imaging/test_pattern.h"

namespace jenga {
namespace {

// quality 80 with 4:2:0 chroma: a few levels on smooth gradients, more on
// the red square's edges; 4 levels mean absolute error is generous for that
constexpr double kMaxMeanError = 4.0;

TEST(Jpeg, RoundTripKeepsSizeAndPixels) {
  const Image img = testing::test_pattern(160, 120);
  const auto bytes = encode_jpeg(img);
  ASSERT_GT(bytes.size(), 100u);
  EXPECT_EQ(bytes[0], 0xFF);  // SOI marker
  EXPECT_EQ(bytes[1], 0xD8);
  const Image back = decode_jpeg(bytes);
  ASSERT_EQ(back.width, 160);
  ASSERT_EQ(back.height, 120);
  EXPECT_LT(testing::mean_abs_difference(img, back), kMaxMeanError);
  const Rgb8 inside = back.at(60, 45);  // in the red square
  EXPECT_GT(inside.r, 180);
  EXPECT_LT(inside.g, 90);
}

TEST(Jpeg, BottomUpRgbxIsFlippedBack) {
  // the renderer's layout: RGBA rows, bottom row first
  const int w = 64, h = 48;
  std::vector<uint8_t> rgbx(static_cast<size_t>(w) * h * 4, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &rgbx[(static_cast<size_t>(y) * w + x) * 4];
      p[0] = y < h / 2 ? 250 : 5;  // bottom half (first rows) red
      p[1] = 5;
      p[2] = y < h / 2 ? 5 : 250;  // top half blue
    }
  JpegEncoder enc;
  const Image back = decode_jpeg(enc.encode_pixels(rgbx.data(), w, h, 4, true));
  EXPECT_GT(back.at(w / 2, 4).b, 200);       // top of the picture: blue
  EXPECT_GT(back.at(w / 2, h - 5).r, 200);   // bottom: red
}

TEST(Jpeg, EncoderReusesItsBuffer) {
  JpegEncoder enc;
  const Image img = testing::test_pattern(96, 64);
  const auto a = enc.encode(img);
  const auto b = enc.encode(img);
  EXPECT_EQ(a, b);  // deterministic
}

TEST(Jpeg, RejectsBadInput) {
  JpegEncoder enc;
  const Image img = testing::test_pattern(16, 16);
  JpegOptions bad;
  bad.quality = 0;
  EXPECT_THROW(enc.encode(img, bad), std::invalid_argument);
  EXPECT_THROW(enc.encode(Image()), std::invalid_argument);
  EXPECT_THROW(decode_jpeg({1, 2, 3}), std::runtime_error);
}

}  // namespace
}  // namespace jenga
