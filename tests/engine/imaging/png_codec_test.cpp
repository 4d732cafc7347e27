#include "engine/imaging/png_codec.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "tests/engine/imaging/test_pattern.h"

namespace jenga {
namespace {

TEST(Png, RoundTripIsLossless) {
  const Image img = testing::test_pattern(123, 77);  // odd sizes: no row padding assumptions
  const auto bytes = encode_png(img);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes[1], 'P');
  const Image back = decode_png(bytes);
  EXPECT_EQ(back.width, 123);
  EXPECT_EQ(back.height, 77);
  EXPECT_EQ(back.rgb, img.rgb);
}

TEST(Png, FileRoundTrip) {
  const std::string path = ::testing::TempDir() + "png_codec_test.png";
  const Image img = testing::test_pattern(32, 20);
  write_png(path, img);
  EXPECT_EQ(read_png(path).rgb, img.rgb);
  std::remove(path.c_str());
}

TEST(Png, RejectsGarbage) {
  EXPECT_THROW(decode_png({0, 1, 2, 3, 4, 5, 6, 7, 8}), std::runtime_error);
  EXPECT_THROW(encode_png(Image()), std::invalid_argument);
  EXPECT_THROW(read_png("/nonexistent/x.png"), std::runtime_error);
}

}  // namespace
}  // namespace jenga
