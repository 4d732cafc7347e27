#include "engine/render/post_aa.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace jenga {

namespace {

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define JENGA_AA_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define JENGA_AA_CLONES
#endif

// green-weighted luma, 0..255 (what FXAA calls "luma from green and red"),
// of one RGBA pixel read as a little-endian word
inline uint8_t luma_of(uint32_t p) {
  return static_cast<uint8_t>(((p & 0xffu) * 77 + ((p >> 8) & 0xffu) * 150 + ((p >> 16) & 0xffu) * 29) >> 8);
}

// one blended pixel, written back once no edge search reads its row again
struct Write {
  int x;
  uint8_t rgb[3];
};

// the threshold sweep of one row of lumas: pass[x] = 1 where the luma range
// of the pixel and its four neighbours may pass the threshold. Built for AVX2
// too (chosen at load time where the CPU has it): 32 pixels a step
JENGA_AA_CLONES void mark_row(const uint8_t* row, int w, uint8_t abs8, uint16_t rel16, uint8_t* pass) {
  const uint8_t* up = row - w;
  const uint8_t* down = row + w;
  for (int x = 1; x < w - 1; ++x) {
    const uint8_t c = row[x], nn = up[x], s = down[x], e = row[x + 1], wv = row[x - 1];
    const uint8_t mx = std::max(std::max(std::max(c, nn), std::max(s, e)), wv);
    const uint8_t mn = std::min(std::min(std::min(c, nn), std::min(s, e)), wv);
    const uint8_t range = static_cast<uint8_t>(mx - mn);
    const uint16_t lhs = static_cast<uint16_t>((static_cast<uint16_t>(range) << 8) + 255);
    const uint16_t rhs = static_cast<uint16_t>(rel16 * mx);
    pass[x] = static_cast<uint8_t>((range >= abs8) & (lhs >= rhs));
  }
}

// The edge pass of row y: reads the original colours in rgba and the lumas,
// appends the pixels it changes to `out` (rgba itself is left as it is, so
// the next pixel and the next row see the original colours). A first sweep
// over the row, in 8- and 16-bit lanes the compiler vectorises, marks the
// pixels whose local luma range passes the threshold (a few per cent); only
// those walk the edge.
void aa_row(const uint8_t* rgba, const uint8_t* lum, int w, int h, int y, const PostAaOptions& o, uint8_t* pass,
            std::vector<int>& candidates, std::vector<Write>& out) {
  // range >= max(absolute, int(relative * max)) loosened to a superset in
  // integers: int(r * m) > r * m - 1, so a passing pixel has
  // (range + 1) * 256 > floor(256 r) * max, i.e. range * 256 + 255 >= floor(256 r) * max
  const int rel256 = std::clamp(static_cast<int>(std::floor(o.threshold_relative * 256.0f)), 0, 256);
  const int abs_threshold = std::clamp(o.threshold_absolute, 0, 256);
  const uint8_t* row = lum + static_cast<size_t>(y) * w;
  const uint8_t* up = row - w;
  const uint8_t* down = row + w;
  if (abs_threshold > 255) return;  // no 8-bit range reaches it
  const uint8_t abs8 = static_cast<uint8_t>(abs_threshold);
  const uint16_t rel16 = static_cast<uint16_t>(rel256);
  mark_row(row, w, abs8, rel16, pass);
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
    // the exact float test (the integer one above lets through a superset)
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

    const uint8_t* a = rgba + 4 * (static_cast<size_t>(y) * w + x);
    const uint8_t* b = rgba + 4 * (static_cast<size_t>(y + step_y) * w + x + step_x);
    Write wr{x, {}};
    for (int k = 0; k < 3; ++k) wr.rgb[k] = static_cast<uint8_t>(a[k] + blend * (b[k] - a[k]) + 0.5f);
    out.push_back(wr);
  }
}

void apply(uint8_t* rgba, int w, int y, const std::vector<Write>& writes) {
  uint8_t* row = rgba + 4 * static_cast<size_t>(y) * w;
  for (const Write& wr : writes) std::memcpy(row + 4 * wr.x, wr.rgb, 3);
}

// The edge pass over rows [y_begin, y_end). A row's blends are written once
// the next row is done (row y reads rows y - 1 .. y + 1); the first and the
// last row's wait in `held` until the other half, which reads them too, has
// finished.
struct Half {
  std::vector<uint8_t> pass;
  std::vector<int> candidates;
  std::vector<Write> prev, cur, first;
  int first_y = -1, last_y = -1;

  void run(uint8_t* rgba, const uint8_t* lum, int w, int h, int y_begin, int y_end, const PostAaOptions& o) {
    pass.assign(static_cast<size_t>(w), 0);
    candidates.reserve(static_cast<size_t>(w));
    prev.clear();
    first.clear();
    first_y = last_y = -1;
    for (int y = std::max(1, y_begin); y < std::min(h - 1, y_end); ++y) {
      cur.clear();
      aa_row(rgba, lum, w, h, y, o, pass.data(), candidates, cur);
      if (first_y < 0) {
        first_y = y;
        std::swap(first, cur);
        continue;
      }
      if (last_y >= 0) apply(rgba, w, last_y, prev);
      std::swap(prev, cur);
      last_y = y;
    }
  }
  void finish(uint8_t* rgba, int w) {
    if (first_y >= 0) apply(rgba, w, first_y, first);
    if (last_y >= 0) apply(rgba, w, last_y, prev);
  }
};

// lumas of pixels [begin, end), and a copy of them into `copy` when given
JENGA_AA_CLONES void luma_range(const uint8_t* rgba, uint8_t* lum, size_t begin, size_t end, uint8_t* copy) {
  if (copy != nullptr) std::memcpy(copy + 4 * begin, rgba + 4 * begin, 4 * (end - begin));
  for (size_t i = begin; i < end; ++i) {
    uint32_t p;
    std::memcpy(&p, rgba + 4 * i, 4);
    lum[i] = luma_of(p);
  }
}

}  // namespace

void post_aa(uint8_t* rgba, int w, int h, std::vector<uint8_t>& scratch, const PostAaOptions& o, uint8_t* before) {
  if (w < 3 || h < 3) {
    if (before != nullptr) std::memcpy(before, rgba, static_cast<size_t>(w) * h * 4);
    return;
  }
  const size_t n = static_cast<size_t>(w) * h;
  // scratch: the lumas. The colours are read in place: blends are held back
  // until nothing reads their pixels' originals (Half), so no copy is made
  scratch.resize(n);
  uint8_t* lum = scratch.data();
  // two halves on two threads: llvmpipe's workers are idle while this runs.
  // First the lumas (each half its own pixels), then, once both are done (an
  // edge walk reads lumas across the middle), the edge pass
  const int mid = h / 2;
  const size_t split = static_cast<size_t>(mid) * w;
  std::thread lower([&] { luma_range(rgba, lum, 0, split, before); });
  luma_range(rgba, lum, split, n, before);
  lower.join();
  Half lower_half, upper_half;
  lower = std::thread([&] { lower_half.run(rgba, lum, w, h, 0, mid, o); });
  upper_half.run(rgba, lum, w, h, mid, h, o);
  lower.join();
  lower_half.finish(rgba, w);
  upper_half.finish(rgba, w);
}

void post_aa_region(const uint8_t* raw, uint8_t* out, int w, int h, int x0, int y0, int x1, int y1,
                    std::vector<uint8_t>& piece_buf, std::vector<uint8_t>& scratch, const PostAaOptions& o) {
  const int r = post_aa_reach(o);
  // the pixels written (one reach out) and the piece they are computed on
  // (two): a pixel one reach from the piece's cut edge reads nothing past it
  const int wx0 = std::max(0, x0 - r), wy0 = std::max(0, y0 - r), wx1 = std::min(w, x1 + r), wy1 = std::min(h, y1 + r);
  const int px0 = std::max(0, x0 - 2 * r), py0 = std::max(0, y0 - 2 * r);
  const int px1 = std::min(w, x1 + 2 * r), py1 = std::min(h, y1 + 2 * r);
  if (wx0 >= wx1 || wy0 >= wy1) return;
  const int pw = px1 - px0, ph = py1 - py0;
  const size_t piece_bytes = static_cast<size_t>(pw) * ph * 4;
  if (piece_buf.size() < piece_bytes) piece_buf.resize(piece_bytes);
  uint8_t* piece = piece_buf.data();
  for (int y = py0; y < py1; ++y)
    std::memcpy(piece + static_cast<size_t>(y - py0) * pw * 4, raw + (static_cast<size_t>(y) * w + px0) * 4,
                static_cast<size_t>(pw) * 4);
  post_aa(piece, pw, ph, scratch, o);
  for (int y = wy0; y < wy1; ++y)
    std::memcpy(out + (static_cast<size_t>(y) * w + wx0) * 4,
                piece + (static_cast<size_t>(y - py0) * pw + (wx0 - px0)) * 4, static_cast<size_t>(wx1 - wx0) * 4);
}

}  // namespace jenga
