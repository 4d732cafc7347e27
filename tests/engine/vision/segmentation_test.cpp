#include "engine/vision/segmentation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace jenga {
namespace {

TEST(Segmentation, WoodAgainstTable) {
  Image img(4, 1);
  img.set(0, 0, {92, 99, 107});    // table
  img.set(1, 0, {219, 171, 112});  // lit maple
  img.set(2, 0, {120, 92, 70});    // maple in shadow
  img.set(3, 0, {60, 62, 66});     // table in shadow
  EXPECT_EQ(wood_mask(img), (std::vector<uint8_t>{0, 1, 1, 0}));
}

TEST(Segmentation, ComponentsAndMoments) {
  // a 20 x 6 bar rotated by 30 degrees, and a separate 3 x 3 square
  const int w = 60, h = 40;
  std::vector<uint8_t> mask(w * h, 0);
  const double a = M_PI / 6, cu = 25, cv = 20;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double du = x + 0.5 - cu, dv = y + 0.5 - cv;
      const double along = du * std::cos(a) + dv * std::sin(a), across = -du * std::sin(a) + dv * std::cos(a);
      if (std::abs(along) < 10 && std::abs(across) < 3) mask[y * w + x] = 1;
    }
  for (int y = 2; y < 5; ++y)
    for (int x = 52; x < 55; ++x) mask[y * w + x] = 1;
  const auto blobs = connected_components(mask, w, h, 1);
  ASSERT_EQ(blobs.size(), 2u);
  const Blob& bar = blobs[0].area > blobs[1].area ? blobs[0] : blobs[1];
  EXPECT_NEAR(bar.area, 120, 8);
  EXPECT_NEAR(bar.centroid().x(), cu, 0.1);
  EXPECT_NEAR(bar.centroid().y(), cv, 0.1);
  EXPECT_NEAR(bar.orientation(), a, 0.03);
  EXPECT_FALSE(bar.touches_border);
  // the noise floor drops the square
  EXPECT_EQ(connected_components(mask, w, h, 20).size(), 1u);
}

TEST(Segmentation, DiagonalNeighboursConnect) {
  std::vector<uint8_t> mask = {1, 0, 0, 1};  // 2 x 2, diagonal
  EXPECT_EQ(connected_components(mask, 2, 2, 1).size(), 1u);
}

}  // namespace
}  // namespace jenga
