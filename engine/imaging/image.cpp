#include "engine/imaging/image.h"

#include <stdexcept>

namespace jenga {

Image::Image(int w, int h) : width(w), height(h) {
  if (w < 0 || h < 0 || w > kMaxImageSide || h > kMaxImageSide)
    throw std::invalid_argument("Image: size " + std::to_string(w) + "x" + std::to_string(h) +
                                " outside 0.." + std::to_string(kMaxImageSide));
  rgb.assign(static_cast<size_t>(w) * h * 3, 0);
}

double luma(Rgb8 c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

}  // namespace jenga
