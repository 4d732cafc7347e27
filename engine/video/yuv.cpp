#include "engine/video/yuv.h"

#include <cstddef>
#include <cstring>

namespace jenga {

namespace {

// BT.709: Kr = 0.2126, Kb = 0.0722; limited range scales Y' by 219/255 and
// Cb, Cr by 224/255. Coefficients in 1/2^16, rounded.
constexpr int kShift = 16;
constexpr double kScale = 1 << kShift;
constexpr double kKr = 0.2126, kKb = 0.0722, kKg = 1.0 - kKr - kKb;
constexpr int fix(double c) { return static_cast<int>(c * kScale + (c < 0 ? -0.5 : 0.5)); }
constexpr int kYr = fix(219.0 / 255.0 * kKr), kYg = fix(219.0 / 255.0 * kKg), kYb = fix(219.0 / 255.0 * kKb);
constexpr double kCbScale = 224.0 / 255.0 * 0.5 / (1.0 - kKb), kCrScale = 224.0 / 255.0 * 0.5 / (1.0 - kKr);
constexpr int kUr = fix(-kKr * kCbScale), kUg = fix(-kKg * kCbScale), kUb = fix((1.0 - kKb) * kCbScale);
constexpr int kVr = fix((1.0 - kKr) * kCrScale), kVg = fix(-kKg * kCrScale), kVb = fix(-kKb * kCrScale);
constexpr int kYOffset = (16 << kShift) + (1 << (kShift - 1));    // +16, rounded
constexpr int kCOffset = (128 << kShift) + (1 << (kShift - 1));  // +128, rounded

// picture rows y and y + 1 (top-down) in the source's order, and the output
// rows they become: two luma rows, one row of each chroma plane
struct RowPair {
  const uint8_t* r0;
  const uint8_t* r1;
  uint8_t *y0, *y1, *u, *v;
};

inline RowPair row_pair(const uint8_t* pixels, int h, ptrdiff_t stride, bool bottom_up, const YuvPlanes& out, int y) {
  RowPair p;
  p.r0 = pixels + (bottom_up ? h - 1 - y : y) * stride;
  p.r1 = bottom_up ? p.r0 - stride : p.r0 + stride;
  p.y0 = out.y + static_cast<ptrdiff_t>(y) * out.y_stride;
  p.y1 = p.y0 + out.y_stride;
  p.u = out.u + static_cast<ptrdiff_t>(y / 2) * out.u_stride;
  p.v = out.v + static_cast<ptrdiff_t>(y / 2) * out.v_stride;
  return p;
}

template <int C>
void convert(const uint8_t* pixels, int w, int h, bool bottom_up, const YuvPlanes& out) {
  const ptrdiff_t stride = static_cast<ptrdiff_t>(w) * C;
  for (int y = 0; y < h; y += 2) {
    const auto [r0, r1, y0, y1, u, v] = row_pair(pixels, h, stride, bottom_up, out, y);
    for (int x = 0; x < w; x += 2) {
      const uint8_t* a = r0 + x * C;
      const uint8_t* b = r1 + x * C;
      y0[x] = static_cast<uint8_t>((kYr * a[0] + kYg * a[1] + kYb * a[2] + kYOffset) >> kShift);
      y0[x + 1] = static_cast<uint8_t>((kYr * a[C] + kYg * a[C + 1] + kYb * a[C + 2] + kYOffset) >> kShift);
      y1[x] = static_cast<uint8_t>((kYr * b[0] + kYg * b[1] + kYb * b[2] + kYOffset) >> kShift);
      y1[x + 1] = static_cast<uint8_t>((kYr * b[C] + kYg * b[C + 1] + kYb * b[C + 2] + kYOffset) >> kShift);
      // chroma of the 2x2 block's mean colour (sums of 4: a further shift of 2)
      const int sr = a[0] + a[C] + b[0] + b[C], sg = a[1] + a[C + 1] + b[1] + b[C + 1],
                sb = a[2] + a[C + 2] + b[2] + b[C + 2];
      u[x / 2] = static_cast<uint8_t>((kUr * sr + kUg * sg + kUb * sb + 4 * kCOffset) >> (kShift + 2));
      v[x / 2] = static_cast<uint8_t>((kVr * sr + kVg * sg + kVb * sb + 4 * kCOffset) >> (kShift + 2));
    }
  }
}

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define JENGA_YUV_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define JENGA_YUV_CLONES
#endif

// the same for RGBA, in two simple sweeps a row pair that the compiler
// vectorises (built for AVX2 too, chosen at load time): the lumas of each
// row a pixel at a time, then the chroma a 2x2 block at a time. The render
// thread of a video export converts every frame, so this is on its path
JENGA_YUV_CLONES void convert_rgba(const uint8_t* pixels, int w, int h, bool bottom_up, const YuvPlanes& out) {
  const ptrdiff_t stride = static_cast<ptrdiff_t>(w) * 4;
  for (int y = 0; y < h; y += 2) {
    const auto [r0, r1, y0, y1, u, v] = row_pair(pixels, h, stride, bottom_up, out, y);
    // a pixel read as one little-endian word: r, g, b in its low three bytes
    for (int x = 0; x < w; ++x) {
      uint32_t a, b;
      std::memcpy(&a, r0 + 4 * x, 4);
      std::memcpy(&b, r1 + 4 * x, 4);
      y0[x] = static_cast<uint8_t>((kYr * static_cast<int>(a & 0xff) + kYg * static_cast<int>((a >> 8) & 0xff) +
                                    kYb * static_cast<int>((a >> 16) & 0xff) + kYOffset) >>
                                   kShift);
      y1[x] = static_cast<uint8_t>((kYr * static_cast<int>(b & 0xff) + kYg * static_cast<int>((b >> 8) & 0xff) +
                                    kYb * static_cast<int>((b >> 16) & 0xff) + kYOffset) >>
                                   kShift);
    }
    for (int x = 0; x < w / 2; ++x) {
      uint32_t a0, a1, b0, b1;
      std::memcpy(&a0, r0 + 8 * x, 4);
      std::memcpy(&a1, r0 + 8 * x + 4, 4);
      std::memcpy(&b0, r1 + 8 * x, 4);
      std::memcpy(&b1, r1 + 8 * x + 4, 4);
      auto channel = [&](int shift) {
        return static_cast<int>(((a0 >> shift) & 0xff) + ((a1 >> shift) & 0xff) + ((b0 >> shift) & 0xff) +
                                ((b1 >> shift) & 0xff));
      };
      const int sr = channel(0), sg = channel(8), sb = channel(16);
      u[x] = static_cast<uint8_t>((kUr * sr + kUg * sg + kUb * sb + 4 * kCOffset) >> (kShift + 2));
      v[x] = static_cast<uint8_t>((kVr * sr + kVg * sg + kVb * sb + 4 * kCOffset) >> (kShift + 2));
    }
  }
}

}  // namespace

void rgb_to_yuv420(const uint8_t* pixels, int width, int height, int channels, bool bottom_up,
                   const YuvPlanes& out) {
  if (channels == 4 && width % 2 == 0 && height % 2 == 0)
    convert_rgba(pixels, width, height, bottom_up, out);
  else if (channels == 4)
    convert<4>(pixels, width, height, bottom_up, out);
  else
    convert<3>(pixels, width, height, bottom_up, out);
}

}  // namespace jenga
