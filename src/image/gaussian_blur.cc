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
  // One kernel tap at a time over a whole row (contiguous, vectorised); each value still sums its
  // taps in the same order (lowest offset first). Borders clamp.
  std::vector<float>& d = *data;
  std::vector<float> tmp(d.size(), 0.0f);
  const int row = w * channels;
  for (int y = 0; y < h; ++y) {
    const float* src = &d[size_t(y) * row];
    float* dst = &tmp[size_t(y) * row];
    for (int i = -r; i <= r; ++i) {
      const float k = kernel[i + r];
      const int begin = std::clamp(-i, 0, w), end = std::clamp(w - i, 0, w);  // x + i inside
      for (int x = 0; x < begin; ++x)
        for (int c = 0; c < channels; ++c) dst[x * channels + c] += k * src[c];
      for (int j = begin * channels; j < end * channels; ++j) dst[j] += k * src[j + i * channels];
      for (int x = std::max(end, begin); x < w; ++x)
        for (int c = 0; c < channels; ++c) dst[x * channels + c] += k * src[(w - 1) * channels + c];
    }
  }
  std::fill(d.begin(), d.end(), 0.0f);
  for (int y = 0; y < h; ++y) {
    float* dst = &d[size_t(y) * row];
    for (int i = -r; i <= r; ++i) {
      const float k = kernel[i + r];
      const float* src = &tmp[size_t(std::clamp(y + i, 0, h - 1)) * row];
      for (int j = 0; j < row; ++j) dst[j] += k * src[j];
    }
  }
}

}  // namespace lvba
