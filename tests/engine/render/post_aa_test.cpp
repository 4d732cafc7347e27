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

// A region's pass gives exactly the whole-image pass's pixels inside the
// rectangle and one reach around it, and leaves the rest of `out` alone:
// rectangles inside the image, on its edges and in its corners, on a picture
// of many edges (discs and a ramp, in colour)
TEST(PostAa, RegionMatchesTheWholeImagePass) {
  const int w = 160, h = 120;
  std::vector<uint8_t> raw(static_cast<size_t>(w) * h * 4);
  std::mt19937 rng(7);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &raw[(static_cast<size_t>(y) * w + x) * 4];
      const bool disc = std::hypot((x % 40) - 20.0, (y % 30) - 15.0) < 11.0;
      p[0] = disc ? 230 : static_cast<uint8_t>(2 * y);
      p[1] = disc ? 40 : static_cast<uint8_t>(x);
      p[2] = static_cast<uint8_t>(disc ? 90 : rng() % 24);
      p[3] = 255;
    }
  std::vector<uint8_t> whole = raw, scratch, piece;
  post_aa(whole.data(), w, h, scratch);
  const int r = post_aa_reach();
  struct Rect { int x0, y0, x1, y1; };
  for (const Rect& q : {Rect{50, 40, 90, 70}, Rect{0, 0, 30, 25}, Rect{140, 100, 160, 120}, Rect{0, 55, 160, 60},
                        Rect{77, 0, 78, 120}, Rect{10, 10, 150, 110}}) {
    std::vector<uint8_t> out(raw.size(), 7);  // a stale picture: must be left where not written
    post_aa_region(raw.data(), out.data(), w, h, q.x0, q.y0, q.x1, q.y1, piece, scratch);
    int written = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = (static_cast<size_t>(y) * w + x) * 4;
        const bool inside = x >= q.x0 - r && x < q.x1 + r && y >= q.y0 - r && y < q.y1 + r;
        for (int c = 0; c < 4; ++c) {
          if (inside)
            ASSERT_EQ(out[i + c], whole[i + c]) << "rect " << q.x0 << "," << q.y0 << " pixel " << x << "," << y;
          else
            ASSERT_EQ(out[i + c], 7) << "rect " << q.x0 << "," << q.y0 << " pixel " << x << "," << y;
        }
        written += inside;
      }
    EXPECT_GT(written, 0);
  }
  EXPECT_NE(whole, raw);  // the picture has edges the pass blends
}

}  // namespace
}  // namespace jenga
