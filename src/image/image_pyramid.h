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
  bool Sample(double x, double y, Eigen::Vector3d* value, Eigen::Vector3d* dx = nullptr, Eigen::Vector3d* dy = nullptr) const;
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
