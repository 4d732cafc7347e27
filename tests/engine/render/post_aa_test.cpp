#include "engine/render/post_aa.h"

#include <gtest/gtest.h>

#include <cmath>

namespace jenga {
namespace {

std::vector<uint8_t> image(int w, int h, auto colour) {
  std::vector<uint8_t> px(static_cast<size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint8_t c = colour(x, y);
      uint8_t* p = &px[(static_cast<size_t>(y) * w + x) * 4];
      p[0] = p[1] = p[2] = c;
      p[3] = 255;
    }
  return px;
}

TEST(PostAa, FlatImageUntouched) {
  auto px = image(32, 32, [](int, int) { return uint8_t(120); });
  const auto before = px;
  std::vector<uint8_t> scratch;
  post_aa(px.data(), 32, 32, scratch);
  EXPECT_EQ(px, before);
}

TEST(PostAa, StaircaseEdgeGetsIntermediateLevels) {
  // a shallow aliased edge: y < x / 4, white below black, hard steps
  const int w = 64, h = 32;
  auto px = image(w, h, [](int x, int y) { return uint8_t(y < x / 4 ? 255 : 0); });
  std::vector<uint8_t> scratch;
  post_aa(px.data(), w, h, scratch);
  int intermediate = 0;
  for (size_t i = 0; i < px.size(); i += 4) intermediate += (px[i] > 20 && px[i] < 235) ? 1 : 0;
  EXPECT_GT(intermediate, 20);  // most of the ~60 edge pixels
  // far from the edge nothing changes
  EXPECT_EQ(px[(static_cast<size_t>(30) * w + 2) * 4], 0);
  EXPECT_EQ(px[(static_cast<size_t>(0) * w + 60) * 4], 255);
}

}  // namespace
}  // namespace jenga
