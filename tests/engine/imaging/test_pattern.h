// A smooth test picture with a hard-edged square: something an encoder must
// keep recognisable. Shared by the codec tests.
#pragma once

#include <cstdlib>

#include "engine/imaging/image.h"

namespace jenga::testing {

inline Image test_pattern(int w, int h) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool square = x > w / 4 && x < w / 2 && y > h / 4 && y < h / 2;
      img.set(x, y, square ? Rgb8{230, 40, 30} : Rgb8{uint8_t(255 * x / w), uint8_t(255 * y / h), 128});
    }
  return img;
}

inline double mean_abs_difference(const Image& a, const Image& b) {
  double sum = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  return sum / static_cast<double>(a.rgb.size());
}

}  // namespace jenga::testing
