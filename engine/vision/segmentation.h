// Pixel-level half of the vision sensor: which pixels are wood (against the
// neutral grey-blue table), and the connected blobs of those pixels with
// their image moments.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "engine/imaging/image.h"

namespace jenga {

// A pixel is wood when its red exceeds its blue by this much (0..255). The
// table is neutral to bluish (R - B about -15), lit maple about +100 and
// maple in shadow still +35; an anti-aliased edge pixel crosses the
// threshold near half coverage, which keeps blob areas unbiased.
struct WoodThreshold {
  int min_red_minus_blue = 30;
};

std::vector<uint8_t> wood_mask(const Image& image, const WoodThreshold& threshold = {});

struct Blob {
  int64_t area = 0;  // pixels
  // sums over the pixel centres (i + 0.5, j + 0.5)
  double su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
  int min_x = 0, max_x = 0, min_y = 0, max_y = 0;
  bool touches_border = false;

  Eigen::Vector2d centroid() const { return {su / area, sv / area}; }
  // central second moments per unit area, each pixel a unit square (hence + 1/12)
  Eigen::Matrix2d covariance() const;
  // orientation of the major axis in the image, rad in (-pi/2, pi/2]
  double orientation() const;
};

// 8-connected components of the non-zero mask pixels; blobs smaller than
// min_area pixels are dropped as noise
std::vector<Blob> connected_components(const std::vector<uint8_t>& mask, int width, int height, int64_t min_area);

}  // namespace jenga
