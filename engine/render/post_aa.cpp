#include "engine/render/post_aa.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace jenga {

namespace {

// green-weighted luma, 0..255 (what FXAA calls "luma from green and red")
inline int luma_of(const uint8_t* p) { return (p[0] * 77 + p[1] * 150 + p[2] * 29) >> 8; }

// the edge pass over rows [y_begin, y_end): reads src and lum, writes rgba.
// A first sweep over each row, simple enough for the compiler to vectorise,
// marks the pixels whose local luma range passes the threshold (a few per
// cent); only those walk the edge.
void aa_rows(uint8_t* rgba, const uint8_t* src, const uint8_t* lum, int w, int h, int y_begin, int y_end,
             const PostAaOptions& o, std::vector<int>& candidates) {
  // range >= max(absolute, int(relative * max)) loosened to integers that
  // vectorise: int(r * m) > r * m - 1, so a passing pixel has
  // (range + 1) * 256 > floor(256 r) * max
  const int rel256 = static_cast<int>(std::floor(o.threshold_relative * 256.0f));
  std::vector<uint8_t> pass(static_cast<size_t>(w));

  for (int y = std::max(1, y_begin); y < std::min(h - 1, y_end); ++y) {
    const uint8_t* row = lum + static_cast<size_t>(y) * w;
    const uint8_t* up = row - w;
    const uint8_t* down = row + w;
    for (int x = 1; x < w - 1; ++x) {
      const int c = row[x], nn = up[x], s = down[x], e = row[x + 1], wv = row[x - 1];
      const int mx = std::max(std::max(std::max(c, nn), std::max(s, e)), wv);
      const int mn = std::min(std::min(std::min(c, nn), std::min(s, e)), wv);
      const int range = mx - mn;
      pass[x] = (range >= o.threshold_absolute) & ((range + 1) * 256 > rel256 * mx);
    }
    candidates.clear();
    for (int x = 1; x < w - 1;) {
      uint64_t word = 0;  // eight flags at once: most of a row is flat
      if (x + 8 <= w - 1) std::memcpy(&word, &pass[x], 8);
      if (x + 8 <= w - 1 && word == 0) {
        x += 8;
        continue;
      }
      if (pass[x]) candidates.push_back(x);
      ++x;
    }

    for (const int x : candidates) {
      const int c = row[x], nn = up[x], s = down[x], e = row[x + 1], wv = row[x - 1];
      const int mx = std::max({c, nn, s, e, wv}), mn = std::min({c, nn, s, e, wv});
      const int range = mx - mn;
      // the exact float test of the original pass (the integer one above lets through a superset)
      if (range < std::max(o.threshold_absolute, static_cast<int>(o.threshold_relative * mx))) continue;

      // the edge runs horizontally when the vertical second difference dominates
      const int ne = up[x + 1], nw = up[x - 1], se = down[x + 1], sw = down[x - 1];
      const int edge_h = std::abs(nw + ne - 2 * nn) + 2 * std::abs(wv + e - 2 * c) + std::abs(sw + se - 2 * s);
      const int edge_v = std::abs(nw + sw - 2 * wv) + 2 * std::abs(nn + s - 2 * c) + std::abs(ne + se - 2 * e);
      const bool horizontal = edge_v >= edge_h;  // (edge_v measures changes across rows)

      // the neighbour across the edge with the larger step
      const int l_neg = horizontal ? nn : wv, l_pos = horizontal ? s : e;
      const int g_neg = std::abs(l_neg - c), g_pos = std::abs(l_pos - c);
      const bool to_pos = g_pos >= g_neg;
      const int step_x = horizontal ? 0 : (to_pos ? 1 : -1), step_y = horizontal ? (to_pos ? 1 : -1) : 0;
      // in integers, as sums of two lumas: the edge's mean luma times 2, and
      // the gradient that ends it times 4 (FXAA's 0.25 of the larger step)
      const int edge2 = c + (to_pos ? l_pos : l_neg);
      const int grad4 = std::max(g_neg, g_pos);

      // walk along the edge both ways until the luma pair leaves the edge:
      // |pair/2 - edge2/2| >= grad4/4; past the image border the walk reads
      // the border pixel again (a clamp)
      const uint8_t* centre = row + x;
      const ptrdiff_t along = horizontal ? 1 : w;
      const ptrdiff_t across = horizontal ? step_y * static_cast<ptrdiff_t>(w) : step_x;
      const int lim_neg = horizontal ? x : y, lim_pos = horizontal ? w - 1 - x : h - 1 - y;
      auto pair2 = [&](int k) {  // k < 0: the negative way
        const uint8_t* p = centre + k * along;
        return p[0] + p[across];
      };
      int d_neg = 1, d_pos = 1;
      bool done_neg = false, done_pos = false;
      int end_neg = edge2, end_pos = edge2;
      for (int k = 1; k <= o.max_search && !(done_neg && done_pos); ++k) {
        if (!done_neg) {
          end_neg = pair2(-std::min(k, lim_neg));
          done_neg = 2 * std::abs(end_neg - edge2) >= grad4;
          d_neg = k;
        }
        if (!done_pos) {
          end_pos = pair2(std::min(k, lim_pos));
          done_pos = 2 * std::abs(end_pos - edge2) >= grad4;
          d_pos = k;
        }
      }
      // blend by the distance to the nearer end of the edge span, when the
      // centre sits on the side of the step that end says is "inside"
      const bool neg_nearer = d_neg < d_pos;
      const int end = neg_nearer ? end_neg : end_pos;
      const bool c_below = 2 * c < edge2;
      float blend = 0.0f;
      if ((end < edge2) != c_below) blend = 0.5f - static_cast<float>(std::min(d_neg, d_pos)) / (d_neg + d_pos);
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

// lumas of pixels [begin, end)
void luma_range(const uint8_t* src, uint8_t* lum, size_t begin, size_t end) {
  for (size_t i = begin; i < end; ++i) lum[i] = static_cast<uint8_t>(luma_of(src + 4 * i));
}

}  // namespace

void post_aa(uint8_t* rgba, int w, int h, std::vector<uint8_t>& scratch, const PostAaOptions& o) {
  if (w < 3 || h < 3) return;
  const size_t n = static_cast<size_t>(w) * h;
  // scratch: the original colours (read from) then the lumas
  scratch.resize(n * 4 + n);
  uint8_t* src = scratch.data();
  uint8_t* lum = scratch.data() + n * 4;
  // two halves on two threads: llvmpipe's workers are idle while this runs.
  // First the copy and the lumas (each half its own pixels), then, once both
  // are done (an edge walk reads lumas across the middle), the edge pass,
  // each half writing only its own rows
  const int mid = h / 2;
  const size_t split = static_cast<size_t>(mid) * w;
  std::vector<int> candidates_lower, candidates_upper;
  candidates_lower.reserve(static_cast<size_t>(w));
  candidates_upper.reserve(static_cast<size_t>(w));
  std::thread lower([&] {
    std::memcpy(src, rgba, split * 4);
    luma_range(src, lum, 0, split);
  });
  std::memcpy(src + split * 4, rgba + split * 4, (n - split) * 4);
  luma_range(src, lum, split, n);
  lower.join();
  lower = std::thread([&] { aa_rows(rgba, src, lum, w, h, 0, mid, o, candidates_lower); });
  aa_rows(rgba, src, lum, w, h, mid, h, o, candidates_upper);
  lower.join();
}

}  // namespace jenga
