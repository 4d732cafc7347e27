#include "engine/imaging/image.h"

#include <gtest/gtest.h>

namespace jenga {
namespace {

TEST(Image, SizedAndZeroed) {
  Image img(4, 3);
  EXPECT_EQ(img.rgb.size(), 4u * 3u * 3u);
  EXPECT_EQ(img.at(3, 2), (Rgb8{0, 0, 0}));
  img.set(3, 2, {10, 20, 30});
  EXPECT_EQ(img.at(3, 2), (Rgb8{10, 20, 30}));
  EXPECT_EQ(img.row(2)[9], 10);  // rows top-down, 3 bytes a pixel
}

TEST(Image, RejectsBadSizes) {
  EXPECT_THROW(Image(-1, 4), std::invalid_argument);
  EXPECT_THROW(Image(4, kMaxImageSide + 1), std::invalid_argument);
}

TEST(Image, LumaOfGreyIsItsLevel) { EXPECT_NEAR(luma({100, 100, 100}), 100.0, 1e-9); }

}  // namespace
}  // namespace jenga
