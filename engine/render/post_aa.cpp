#include "engine/render/post_aa.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace jenga {

namespace {

// green-weighted luma, 0..255 (what FXAA calls "luma from green and red")
inline int luma_of(const uint8_t* p) { return (p[0] * 77 + p[1] * 150 + p[2] * 29) >> 8; }

// the edge pass over rows [y_begin, y_end): reads src and lum, writes rgba
void aa_rows(uint8_t* rgba, const uint8_t* src, const uint8_t* lum, int w, int h, int y_begin, int y_end,
             const PostAaOptions& o) {
  auto L = [&](int x, int y) -> int {
    x = std::clamp(x, 0, w - 1);
    y = std::clamp(y, 0, h - 1);
    return lum[static_cast<size_t>(y) * w + x];
  };

  for (int y = std::max(1, y_begin); y < std::min(h - 1, y_end); ++y) {
    const uint8_t* row = lum + static_cast<size_t>(y) * w;
    for (int x = 1; x < w - 1; ++x) {
      const int c = row[x], nn = row[x - w], s = row[x + w], e = row[x + 1], wv = row[x - 1];
      const int mx = std::max({c, nn, s, e, wv}), mn = std::min({c, nn, s, e, wv});
      const int range = mx - mn;
      if (range < std::max(o.threshold_absolute, static_cast<int>(o.threshold_relative * mx))) continue;

      // the edge runs horizontally when the vertical second difference dominates
      const int ne = row[x - w + 1], nw = row[x - w - 1], se = row[x + w + 1], sw = row[x + w - 1];
      const int edge_h = std::abs(nw + ne - 2 * nn) + 2 * std::abs(wv + e - 2 * c) + std::abs(sw + se - 2 * s);
      const int edge_v = std::abs(nw + sw - 2 * wv) + 2 * std::abs(nn + s - 2 * c) + std::abs(ne + se - 2 * e);
      const bool horizontal = edge_v >= edge_h;  // (edge_v measures changes across rows)

      // the neighbour across the edge with the larger step
      const int l_neg = horizontal ? nn : wv, l_pos = horizontal ? s : e;
      const int g_neg = std::abs(l_neg - c), g_pos = std::abs(l_pos - c);
      const bool to_pos = g_pos >= g_neg;
      const int step_x = horizontal ? 0 : (to_pos ? 1 : -1), step_y = horizontal ? (to_pos ? 1 : -1) : 0;
      const float edge_luma = 0.5f * (c + (to_pos ? l_pos : l_neg));
      const float gradient = 0.25f * std::max(g_neg, g_pos);

      // walk along the edge both ways until the luma pair leaves the edge
      const int dx = horizontal ? 1 : 0, dy = horizontal ? 0 : 1;
      auto pair_luma = [&](int px, int py) { return 0.5f * (L(px, py) + L(px + step_x, py + step_y)); };
      int d_neg = 1, d_pos = 1;
      bool done_neg = false, done_pos = false;
      float end_neg = edge_luma, end_pos = edge_luma;
      for (int k = 1; k <= o.max_search && !(done_neg && done_pos); ++k) {
        if (!done_neg) {
          end_neg = pair_luma(x - k * dx, y - k * dy);
          done_neg = std::abs(end_neg - edge_luma) >= gradient;
          d_neg = k;
        }
        if (!done_pos) {
          end_pos = pair_luma(x + k * dx, y + k * dy);
          done_pos = std::abs(end_pos - edge_luma) >= gradient;
          d_pos = k;
        }
      }
      // blend by the distance to the nearer end of the edge span, when the
      // centre sits on the side of the step that end says is "inside"
      const bool neg_nearer = d_neg < d_pos;
      const float end = neg_nearer ? end_neg : end_pos;
      const bool c_below = c < edge_luma;
      float blend = 0.0f;
      if ((end - edge_luma < 0.0f) != c_below) blend = 0.5f - static_cast<float>(std::min(d_neg, d_pos)) / (d_neg + d_pos);
      // sub-pixel aliasing: a pixel unlike its whole neighbourhood
      const float avg = (2.0f * (nn + s + e + wv) + (ne + nw + se + sw)) / 12.0f;
      float sub = std::clamp(std::abs(avg - c) / range, 0.0f, 1.0f);
      sub = sub * sub * (3.0f - 2.0f * sub);
      blend = std::max(blend, sub * sub * 0.75f);
      if (blend <= 0.0f) continue;

      const uint8_t* a = src + 4 * (static_cast<size_t>(y) * w + x);
      const uint8_t* b = src + 4 * (static_cast<size_t>(y + step_y) * w + x + step_x);
      uint8_t* out = rgba + 4 * (static_cast<size_t>(y) * w + x);
      for (int k = 0; k < 3; ++k) out[k] = static_cast<uint8_t>(a[k] + blend * (b[k] - a[k]) + 0.5f);
    }
  }
}

}  // namespace

void post_aa(uint8_t* rgba, int w, int h, std::vector<uint8_t>& scratch, const PostAaOptions& o) {
  if (w < 3 || h < 3) return;
  const size_t n = static_cast<size_t>(w) * h;
  // scratch: the original colours (read from) then the lumas
  scratch.resize(n * 4 + n);
  uint8_t* src = scratch.data();
  uint8_t* lum = scratch.data() + n * 4;
  std::memcpy(src, rgba, n * 4);
  for (size_t i = 0; i < n; ++i) lum[i] = static_cast<uint8_t>(luma_of(src + 4 * i));
  // two halves on two threads: llvmpipe's workers are idle while this runs,
  // and each half writes only its own rows
  const int mid = h / 2;
  std::thread lower([&] { aa_rows(rgba, src, lum, w, h, 0, mid, o); });
  aa_rows(rgba, src, lum, w, h, mid, h, o);
  lower.join();
}

}  // namespace jenga
