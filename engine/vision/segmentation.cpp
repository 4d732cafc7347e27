#include "engine/vision/segmentation.h"

#include <cmath>
#include <stdexcept>

namespace jenga {

std::vector<uint8_t> wood_mask(const Image& image, const WoodThreshold& t) {
  std::vector<uint8_t> mask(static_cast<size_t>(image.width) * image.height);
  const uint8_t* p = image.rgb.data();
  for (size_t i = 0; i < mask.size(); ++i, p += 3) mask[i] = (int(p[0]) - int(p[2])) >= t.min_red_minus_blue ? 1 : 0;
  return mask;
}

Eigen::Matrix2d Blob::covariance() const {
  const Eigen::Vector2d c = centroid();
  Eigen::Matrix2d C;
  C(0, 0) = suu / area - c.x() * c.x() + 1.0 / 12.0;
  C(1, 1) = svv / area - c.y() * c.y() + 1.0 / 12.0;
  C(0, 1) = C(1, 0) = suv / area - c.x() * c.y();
  return C;
}

double Blob::orientation() const {
  const Eigen::Matrix2d C = covariance();
  return 0.5 * std::atan2(2.0 * C(0, 1), C(0, 0) - C(1, 1));
}

std::vector<Blob> connected_components(const std::vector<uint8_t>& mask, int w, int h, int64_t min_area) {
  if (mask.size() != static_cast<size_t>(w) * h) throw std::invalid_argument("connected_components: mask size");
  std::vector<uint8_t> seen(mask.size(), 0);
  std::vector<int> stack;
  std::vector<Blob> blobs;
  for (int y0 = 0; y0 < h; ++y0)
    for (int x0 = 0; x0 < w; ++x0) {
      const size_t i0 = static_cast<size_t>(y0) * w + x0;
      if (!mask[i0] || seen[i0]) continue;
      // flood fill with an explicit stack: blobs can be thousands of pixels
      Blob b;
      b.min_x = b.max_x = x0;
      b.min_y = b.max_y = y0;
      seen[i0] = 1;
      stack.assign(1, static_cast<int>(i0));
      while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        const int x = i % w, y = i / w;
        const double u = x + 0.5, v = y + 0.5;
        ++b.area;
        b.su += u;
        b.sv += v;
        b.suu += u * u;
        b.svv += v * v;
        b.suv += u * v;
        b.min_x = std::min(b.min_x, x);
        b.max_x = std::max(b.max_x, x);
        b.min_y = std::min(b.min_y, y);
        b.max_y = std::max(b.max_y, y);
        if (x == 0 || y == 0 || x == w - 1 || y == h - 1) b.touches_border = true;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
            const size_t j = static_cast<size_t>(ny) * w + nx;
            if (mask[j] && !seen[j]) {
              seen[j] = 1;
              stack.push_back(static_cast<int>(j));
            }
          }
      }
      if (b.area >= min_area) blobs.push_back(b);
    }
  return blobs;
}

}  // namespace jenga
