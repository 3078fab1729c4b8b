#include "image/gaussian_blur.h"

#include <algorithm>
#include <cmath>

namespace lvba {

void GaussianBlurInPlace(std::vector<float>* data, int w, int h, int channels, double sigma) {
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<float> kernel(2 * r + 1);
  float sum = 0;
  for (int i = -r; i <= r; ++i) sum += kernel[i + r] = static_cast<float>(std::exp(-i * i / (2 * sigma * sigma)));
  for (float& v : kernel) v /= sum;
  std::vector<float>& d = *data;
  std::vector<float> tmp(d.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c) {
        float s = 0;
        for (int i = -r; i <= r; ++i) s += kernel[i + r] * d[(size_t(y) * w + std::clamp(x + i, 0, w - 1)) * channels + c];
        tmp[(size_t(y) * w + x) * channels + c] = s;
      }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c) {
        float s = 0;
        for (int i = -r; i <= r; ++i) s += kernel[i + r] * tmp[(size_t(std::clamp(y + i, 0, h - 1)) * w + x) * channels + c];
        d[(size_t(y) * w + x) * channels + c] = s;
      }
}

}  // namespace lvba
