#include "image/image_pyramid.h"

#include "image/gaussian_blur.h"

#include <algorithm>
#include <cmath>

namespace lvba {

ImagePyramid::ImagePyramid(const ImageRgb8& image, int levels, double blur_sigma) {
  FloatImage base;
  base.width = image.width;
  base.height = image.height;
  base.rgb.assign(image.data.begin(), image.data.end());
  levels_.push_back(std::move(base));
  for (int l = 1; l < levels; ++l) {
    const FloatImage& prev = levels_.back();
    FloatImage next;
    next.width = prev.width / 2;
    next.height = prev.height / 2;
    if (next.width < 8 || next.height < 8) break;
    next.rgb.resize(size_t(next.width) * next.height * 3);
    for (int y = 0; y < next.height; ++y)
      for (int x = 0; x < next.width; ++x)
        for (int k = 0; k < 3; ++k) {
          auto at = [&](int xx, int yy) { return prev.rgb[(size_t(yy) * prev.width + xx) * 3 + k]; };
          next.rgb[(size_t(y) * next.width + x) * 3 + k] =
              0.25f * (at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1));
        }
    levels_.push_back(std::move(next));
  }
  if (blur_sigma > 0) {
    for (FloatImage& level : levels_) GaussianBlurInPlace(&level.rgb, level.width, level.height, 3, blur_sigma);
  }
}

}  // namespace lvba
