#include "evaluation/image_metrics.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace lvba {
namespace {

constexpr int kRadius = 5;  // 11 x 11 window
constexpr double kSigma = 1.5;

std::vector<double> GaussianKernel() {
  std::vector<double> k(2 * kRadius + 1);
  double sum = 0;
  for (int i = -kRadius; i <= kRadius; ++i) sum += k[i + kRadius] = std::exp(-i * i / (2 * kSigma * kSigma));
  for (double& v : k) v /= sum;
  return k;
}

// Separable Gaussian filter with zero outside the image (the mask carries the normalisation), from
// `in` into `out` through `tmp` (all w * h). Only rows with `rows[y]` set are written to `out`
// (SSIM reads no others), and input rows without `rows` within the kernel radius are zero by the
// mask and skipped. Each pass adds one kernel tap at a time over a whole row, so the inner loops
// are contiguous and vectorise; every pixel still sums its taps in the same order (lowest offset
// first).
void Blur(const double* in, double* out, double* tmp, int w, int h, const std::vector<double>& kernel,
          const std::vector<char>& rows, const std::vector<char>& near_rows) {
  for (int y = 0; y < h; ++y) {
    double* dst = tmp + size_t(y) * w;
    std::fill(dst, dst + w, 0.0);
    if (!near_rows[y]) continue;
    const double* src = in + size_t(y) * w;
    for (int d = -kRadius; d <= kRadius; ++d) {
      const double k = kernel[d + kRadius];
      const int begin = std::max(0, -d), end = std::min(w, w - d);
      for (int x = begin; x < end; ++x) dst[x] += k * src[x + d];
    }
  }
  for (int y = 0; y < h; ++y) {
    double* dst = out + size_t(y) * w;
    std::fill(dst, dst + w, 0.0);
    if (!rows[y]) continue;
    for (int d = -kRadius; d <= kRadius; ++d) {
      const int yy = y + d;
      if (yy < 0 || yy >= h) continue;
      const double k = kernel[d + kRadius];
      const double* src = tmp + size_t(yy) * w;
      for (int x = 0; x < w; ++x) dst[x] += k * src[x];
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
  const std::vector<double> kernel = GaussianKernel();
  // Thirteen image-sized buffers, kept per thread: allocating them per call made the evaluation
  // spend more time in page faults than in the filter (BENCHMARKS.md).
  thread_local std::vector<double> buffer;
  buffer.resize(13 * n);
  double* m = buffer.data();
  double* weight = m + n;
  double* tmp = weight + n;
  double* in[5] = {tmp + n, tmp + 2 * n, tmp + 3 * n, tmp + 4 * n, tmp + 5 * n};  // x, y, xx, yy, xy
  double* out[5] = {tmp + 6 * n, tmp + 7 * n, tmp + 8 * n, tmp + 9 * n, tmp + 10 * n};
  size_t valid_count = 0;
  std::vector<char> rows(h, 0), near_rows(h, 0);  // rows with a valid pixel; rows within reach of one
  for (size_t k = 0; k < n; ++k) {
    valid_count += (m[k] = valid[k] ? 1.0 : 0.0) > 0;
    if (valid[k]) rows[k / w] = 1;
  }
  if (valid_count == 0) return std::numeric_limits<double>::quiet_NaN();
  for (int y = 0; y < h; ++y) {
    for (int d = -kRadius; d <= kRadius && rows[y]; ++d) {
      if (y + d >= 0 && y + d < h) near_rows[y + d] = 1;
    }
  }
  Blur(m, weight, tmp, w, h, kernel, rows, near_rows);
  const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);
  double total = 0;
  for (int c = 0; c < 3; ++c) {
    for (size_t k = 0; k < n; ++k) {
      const double va = m[k] * a.data[k * 3 + c], vb = m[k] * b.data[k * 3 + c];
      in[0][k] = va, in[1][k] = vb, in[2][k] = va * a.data[k * 3 + c], in[3][k] = vb * b.data[k * 3 + c];
      in[4][k] = va * b.data[k * 3 + c];
    }
    for (int q = 0; q < 5; ++q) Blur(in[q], out[q], tmp, w, h, kernel, rows, near_rows);
    const double *sx = out[0], *sy = out[1], *sxx = out[2], *syy = out[3], *sxy = out[4];
    for (size_t k = 0; k < n; ++k) {
      if (!valid[k]) continue;
      const double wk = weight[k];
      const double mx = sx[k] / wk, my = sy[k] / wk;
      const double vx = std::max(0.0, sxx[k] / wk - mx * mx), vy = std::max(0.0, syy[k] / wk - my * my);
      const double cov = sxy[k] / wk - mx * my;
      total += ((2 * mx * my + c1) * (2 * cov + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
    }
  }
  return total / (3.0 * valid_count);
}

}  // namespace lvba
