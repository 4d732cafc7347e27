#include "engine/render/post_aa.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

// Each changed pixel is a blend of its own original colour and the original
// of one 4-neighbour: the pass reads only originals, however it defers its
// writes and splits rows between threads. A pass that read a neighbour it
// had already blended would land off every such segment.
TEST(PostAa, EveryBlendIsBetweenOriginalNeighbours) {
  std::mt19937_64 rng(7);
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{64, 48}, {37, 3}, {50, 4}, {41, 17}, {8, 33}}) {
    // discs and stripes of random colours: edges of every slope, both ways
    std::vector<uint8_t> px(static_cast<size_t>(w) * h * 4, 255);
    std::uniform_int_distribution<int> colour(0, 255);
    for (int k = 0; k < 6; ++k) {
      const double cx = colour(rng) * w / 255.0, cy = colour(rng) * h / 255.0, r = 2 + colour(rng) % 12;
      const uint8_t c[3] = {uint8_t(colour(rng)), uint8_t(colour(rng)), uint8_t(colour(rng))};
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          if (std::hypot(x - cx, (y - cy) * 0.7) < r || (k == 0 && (x + 2 * y) % 9 < 3))
            for (int i = 0; i < 3; ++i) px[(static_cast<size_t>(y) * w + x) * 4 + i] = c[i];
    }
    const auto before = px;
    std::vector<uint8_t> scratch;
    post_aa(px.data(), w, h, scratch);
    int changed = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = (static_cast<size_t>(y) * w + x) * 4;
        if (std::equal(&px[i], &px[i] + 3, &before[i])) continue;
        ++changed;
        bool on_segment = false;
        const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
        for (int d = 0; d < 4 && !on_segment; ++d) {
          const int nx = x + dx[d], ny = y + dy[d];
          if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
          const size_t j = (static_cast<size_t>(ny) * w + nx) * 4;
          // one blend weight t in [0, 1] for all three channels, to rounding
          double lo = 0.0, hi = 1.0;
          bool ok = true;
          for (int k = 0; k < 3 && ok; ++k) {
            const double a = before[i + k], b = before[j + k], out = px[i + k];
            constexpr double kRound = 0.5 + 1e-6;  // the pass rounds to the nearest level
            if (a == b) {
              ok = std::abs(out - a) <= kRound;
              continue;
            }
            double t0 = (out - kRound - a) / (b - a), t1 = (out + kRound - a) / (b - a);
            if (t0 > t1) std::swap(t0, t1);
            lo = std::max(lo, t0);
            hi = std::min(hi, t1);
            ok = lo <= hi;
          }
          on_segment = ok;
        }
        EXPECT_TRUE(on_segment) << w << "x" << h << " pixel " << x << "," << y;
      }
    EXPECT_GT(changed, 0) << w << "x" << h;
  }
}

// an image under 3 pixels a side has no pixel with a neighbour on every
// side: it is left alone
TEST(PostAa, TinyImagesUntouched) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{2, 2}, {2, 9}, {9, 2}}) {
    auto px = image(w, h, [](int x, int y) { return uint8_t((x + y) % 2 ? 255 : 0); });
    const auto before = px;
    std::vector<uint8_t> scratch;
    post_aa(px.data(), w, h, scratch);
    EXPECT_EQ(px, before) << w << "x" << h;
  }
}

}  // namespace
}  // namespace jenga
