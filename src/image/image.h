#pragma once
// An 8-bit RGB image in memory, row-major, channels interleaved (R, G, B).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace lvba {

struct ImageRgb8 {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> data;  // width * height * 3

  ImageRgb8() = default;
  ImageRgb8(int width, int height) : width(width), height(height), data(size_t(width) * height * 3, 0) {}
  uint8_t* At(int x, int y) { return data.data() + (size_t(y) * width + x) * 3; }
  const uint8_t* At(int x, int y) const { return data.data() + (size_t(y) * width + x) * 3; }
  bool Empty() const { return data.empty(); }
};

// RGB at continuous pixel coordinates in COLMAP's convention (pixel (i, j) covers [i, i+1) x [j, j+1),
// its centre is (i + 0.5, j + 0.5)), bilinear. Returns false outside the area where all four
// neighbouring pixel centres exist.
bool SampleBilinear(const ImageRgb8& image, double x, double y, Eigen::Vector3f* rgb);

// Luminance (Rec. 601 weights) of an RGB value.
// A value on the 8-bit scale, rounded and clamped to [0, 255].
inline uint8_t ToByte(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0l, 255l)); }

inline float Luminance(const Eigen::Vector3f& rgb) { return 0.299f * rgb[0] + 0.587f * rgb[1] + 0.114f * rgb[2]; }

}  // namespace lvba
