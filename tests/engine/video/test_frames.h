// Synthetic frames for the video tests: a colour gradient with a square that
// moves a few pixels a frame, so every frame differs and motion is coded.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "engine/imaging/image.h"

namespace jenga::test {

inline Image test_frame(int w, int h, int k) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool square = x >= 8 + 3 * k && x < 40 + 3 * k && y >= 16 && y < 48;
      img.set(
          x, y,
          square ? Rgb8{230, 40, 30}
                 : Rgb8{static_cast<uint8_t>(255 * x / w), static_cast<uint8_t>(255 * y / h), 128});
    }
  return img;
}

// the same picture as RGBA rows bottom-up (the renderer's read-back)
inline std::vector<uint8_t> to_rgba_bottom_up(const Image& img) {
  std::vector<uint8_t> out(static_cast<size_t>(img.width) * img.height * 4);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgb8 c = img.at(x, y);
      uint8_t* p = &out[(static_cast<size_t>(img.height - 1 - y) * img.width + x) * 4];
      p[0] = c.r;
      p[1] = c.g;
      p[2] = c.b;
      p[3] = 255;
    }
  return out;
}

inline double mean_abs_diff(const Image& a, const Image& b) {
  double sum = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  return sum / static_cast<double>(a.rgb.size());
}

// a fresh directory under the system temp dir, removed by the destructor
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "jenga_video_XXXXXX").string();
    path = mkdtemp(tmpl.data());
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

}  // namespace jenga::test
