#pragma once
// Float RGB image pyramids for the photometric BA. Level 0 is the image; level l+1 averages 2x2
// pixels of level l, so a level-l pixel coordinate is the level-0 coordinate divided by 2^l
// (COLMAP's corner-origin convention makes this exact).

#include <vector>

#include <Eigen/Core>

#include "image/image.h"

namespace lvba {

struct FloatImage {
  int width = 0, height = 0;
  std::vector<float> rgb;  // 3 per pixel, 0..255

  // Bilinear value at continuous coordinates (pixel centres at +0.5) and, when `dx`/`dy` are given,
  // the exact derivative of the bilinear interpolant. False outside the interpolable area.
  // Inline: the photometric BA samples millions of patch pixels per LM iteration.
  bool Sample(double x, double y, Eigen::Vector3d* value, Eigen::Vector3d* dx = nullptr, Eigen::Vector3d* dy = nullptr) const {
    const double u = x - 0.5, v = y - 0.5;
    if (!(u >= 0) || !(v >= 0) || u >= width - 1 || v >= height - 1) return false;
    const int x0 = static_cast<int>(u), y0 = static_cast<int>(v);
    const double ax = u - x0, ay = v - y0;
    const float* a = &rgb[(size_t(y0) * width + x0) * 3];
    const float* b = a + 3;
    const float* c = a + size_t(width) * 3;
    const float* d = c + 3;
    for (int k = 0; k < 3; ++k) {
      const double top = a[k] + ax * (b[k] - a[k]), bottom = c[k] + ax * (d[k] - c[k]);
      (*value)[k] = top + ay * (bottom - top);
      if (dx != nullptr) (*dx)[k] = (1 - ay) * (b[k] - a[k]) + ay * (d[k] - c[k]);
      if (dy != nullptr) (*dy)[k] = bottom - top;
    }
    return true;
  }
};

class ImagePyramid {
 public:
  ImagePyramid() = default;
  // blur_sigma > 0 smooths every level with a Gaussian of that many of its pixels: band-limiting
  // the image keeps bilinear interpolation from biasing sub-pixel alignment.
  ImagePyramid(const ImageRgb8& image, int levels, double blur_sigma = 0.0);
  const FloatImage& Level(int l) const { return levels_.at(l); }
  int NumLevels() const { return static_cast<int>(levels_.size()); }

 private:
  std::vector<FloatImage> levels_;
};

}  // namespace lvba
