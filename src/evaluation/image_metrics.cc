#include "evaluation/image_metrics.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace lvba {
namespace {

constexpr int kRadius = 5;  // 11 x 11 window
constexpr double kSigma = 1.5;

std::vector<float> GaussianKernel() {
  std::vector<double> k(2 * kRadius + 1);
  double sum = 0;
  for (int i = -kRadius; i <= kRadius; ++i) sum += k[i + kRadius] = std::exp(-i * i / (2 * kSigma * kSigma));
  std::vector<float> out;
  for (double v : k) out.push_back(static_cast<float>(v / sum));
  return out;
}

// Separable Gaussian filter with zero outside the image (the mask carries the normalisation), from
// `in` into `out` through `tmp` (all w * h). Only rows with `rows[y]` set are written to `out`
// (SSIM reads no others), and input rows without `rows` within the kernel radius are zero by the
// mask and skipped. Each pass adds one pair of kernel taps (-d and +d) at a time over a whole
// row, so the inner loops are contiguous and vectorise, and every pixel sums in the same order
// (the centre, then outwards). Single precision: four lanes per instruction instead of two, and
// the values it sums are centred 8-bit levels (SSIM's moments are differences of these sums, see
// MaskedSsim).
void Blur(const float* in, float* out, float* tmp, int w, int h, const std::vector<float>& kernel,
          const std::vector<char>& rows, const std::vector<char>& near_rows) {
  // Rows outside near_rows (tmp) and rows (out) are neither written nor ever read.
  for (int y = 0; y < h; ++y) {
    if (!near_rows[y]) continue;
    float* dst = tmp + size_t(y) * w;
    const float* src = in + size_t(y) * w;
    // The kernel is symmetric: the taps at -d and +d share one product where both lie inside
    // the row (the interior), and the border pixels take theirs one at a time.
    for (int x = 0; x < w; ++x) dst[x] = kernel[kRadius] * src[x];
    for (int d = 1; d <= kRadius; ++d) {
      const float k = kernel[kRadius + d];
      for (int x = d; x < w - d; ++x) dst[x] += k * (src[x - d] + src[x + d]);
      for (int x = 0; x < std::min(d, w); ++x) {
        if (x + d < w) dst[x] += k * src[x + d];
      }
      for (int x = std::max(w - d, d); x < w; ++x) {
        if (x - d >= 0) dst[x] += k * src[x - d];
      }
    }
  }
  for (int y = 0; y < h; ++y) {
    if (!rows[y]) continue;
    float* dst = out + size_t(y) * w;
    const float* centre = tmp + size_t(y) * w;
    for (int x = 0; x < w; ++x) dst[x] = kernel[kRadius] * centre[x];
    for (int d = 1; d <= kRadius; ++d) {
      const float k = kernel[kRadius + d];
      const float* above = y - d >= 0 ? tmp + size_t(y - d) * w : nullptr;
      const float* below = y + d < h ? tmp + size_t(y + d) * w : nullptr;
      if (above != nullptr && below != nullptr) {
        for (int x = 0; x < w; ++x) dst[x] += k * (above[x] + below[x]);
      } else if (above != nullptr || below != nullptr) {
        const float* src = above != nullptr ? above : below;
        for (int x = 0; x < w; ++x) dst[x] += k * src[x];
      }
    }
  }
}

}  // namespace

double MaskedPsnr(const ImageRgb8& a, const ImageRgb8& b, const std::vector<uint8_t>& valid) {
  assert(a.width == b.width && a.height == b.height && valid.size() == size_t(a.width) * a.height);
  double sum = 0;
  size_t n = 0;
  for (size_t k = 0; k < valid.size(); ++k) {
    if (!valid[k]) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.data[k * 3 + c]) - double(b.data[k * 3 + c]);
      sum += d * d;
    }
    n += 3;
  }
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const double mse = sum / n;
  if (mse == 0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

double MaskedSsim(const ImageRgb8& a, const ImageRgb8& b, const std::vector<uint8_t>& valid) {
  assert(a.width == b.width && a.height == b.height && valid.size() == size_t(a.width) * a.height);
  const int w = a.width, h = a.height;
  const size_t n = size_t(w) * h;
  const std::vector<float> kernel = GaussianKernel();
  // Thirteen image-sized buffers, kept per thread: allocating them per call made the evaluation
  // spend more time in page faults than in the filter (BENCHMARKS.md).
  thread_local std::vector<float> buffer;
  buffer.resize(13 * n);
  float* m = buffer.data();
  float* weight = m + n;
  float* tmp = weight + n;
  float* in[5] = {tmp + n, tmp + 2 * n, tmp + 3 * n, tmp + 4 * n, tmp + 5 * n};  // x, y, xx, yy, xy
  float* out[5] = {tmp + 6 * n, tmp + 7 * n, tmp + 8 * n, tmp + 9 * n, tmp + 10 * n};
  size_t valid_count = 0;
  std::vector<char> rows(h, 0), near_rows(h, 0);  // rows with a valid pixel; rows within reach of one
  for (size_t k = 0; k < n; ++k) {
    valid_count += (m[k] = valid[k] ? 1.0f : 0.0f) > 0;
    if (valid[k]) rows[k / w] = 1;
  }
  if (valid_count == 0) return std::numeric_limits<double>::quiet_NaN();
  for (int y = 0; y < h; ++y) {
    for (int d = -kRadius; d <= kRadius && rows[y]; ++d) {
      if (y + d >= 0 && y + d < h) near_rows[y + d] = 1;
    }
  }
  Blur(m, weight, tmp, w, h, kernel, rows, near_rows);
  const float c1 = std::pow(0.01f * 255, 2), c2 = std::pow(0.03f * 255, 2);
  // The moments are taken of levels minus 128: variances and covariance do not change with the
  // shift, and the sums of squares stay below 128^2, so in single precision their differences
  // keep about 0.002 of a squared level (against SSIM's c2 = 58.5). The means are shifted back
  // for the luminance term.
  constexpr float kCentre = 128.0f;
  double total = 0;
  for (int c = 0; c < 3; ++c) {
    for (size_t k = 0; k < n; ++k) {
      const float xa = float(a.data[k * 3 + c]) - kCentre, xb = float(b.data[k * 3 + c]) - kCentre;
      const float va = m[k] * xa, vb = m[k] * xb;
      in[0][k] = va, in[1][k] = vb, in[2][k] = va * xa, in[3][k] = vb * xb, in[4][k] = va * xb;
    }
    for (int q = 0; q < 5; ++q) Blur(in[q], out[q], tmp, w, h, kernel, rows, near_rows);
    const float *sx = out[0], *sy = out[1], *sxx = out[2], *syy = out[3], *sxy = out[4];
    for (int y = 0; y < h; ++y) {
      if (!rows[y]) continue;
      const size_t row = size_t(y) * w;
      // Every pixel of the row is computed (so the loop vectorises) and the invalid ones weighed
      // by their mask's 0; their window weight is replaced by 1 to keep them finite.
      float row_total = 0;
#pragma omp simd reduction(+ : row_total)
      for (int x = 0; x < w; ++x) {
        const size_t k = row + x;
        const float wk = m[k] > 0 ? weight[k] : 1.0f;
        const float cx = sx[k] / wk, cy = sy[k] / wk;  // centred means
        const float vx = std::max(0.0f, sxx[k] / wk - cx * cx), vy = std::max(0.0f, syy[k] / wk - cy * cy);
        // Within Cauchy-Schwarz, as exact moments are: rounding must not make a flat patch of two
        // equal images differ.
        const float bound = std::sqrt(vx * vy);
        const float cov = std::min(bound, std::max(-bound, sxy[k] / wk - cx * cy));
        const float mx = cx + kCentre, my = cy + kCentre;
        row_total += m[k] * ((2 * mx * my + c1) * (2 * cov + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
      }
      total += row_total;
    }
  }
  return total / (3.0 * valid_count);
}

}  // namespace lvba
