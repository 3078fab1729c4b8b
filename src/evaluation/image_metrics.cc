#include "evaluation/image_metrics.h"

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

// Separable Gaussian filter with zero outside the image (the mask carries the normalisation).
std::vector<double> Blur(const std::vector<double>& in, int w, int h, const std::vector<double>& kernel) {
  std::vector<double> tmp(in.size(), 0.0), out(in.size(), 0.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int d = -kRadius; d <= kRadius; ++d) {
        const int xx = x + d;
        if (xx >= 0 && xx < w) s += kernel[d + kRadius] * in[size_t(y) * w + xx];
      }
      tmp[size_t(y) * w + x] = s;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int d = -kRadius; d <= kRadius; ++d) {
        const int yy = y + d;
        if (yy >= 0 && yy < h) s += kernel[d + kRadius] * tmp[size_t(yy) * w + x];
      }
      out[size_t(y) * w + x] = s;
    }
  return out;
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
  std::vector<double> m(n);
  size_t valid_count = 0;
  for (size_t k = 0; k < n; ++k) valid_count += (m[k] = valid[k] ? 1.0 : 0.0) > 0;
  if (valid_count == 0) return std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> weight = Blur(m, w, h, kernel);
  const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);
  double total = 0;
  for (int c = 0; c < 3; ++c) {
    std::vector<double> x(n), y(n), xx(n), yy(n), xy(n);
    for (size_t k = 0; k < n; ++k) {
      const double va = m[k] * a.data[k * 3 + c], vb = m[k] * b.data[k * 3 + c];
      x[k] = va, y[k] = vb, xx[k] = va * a.data[k * 3 + c], yy[k] = vb * b.data[k * 3 + c], xy[k] = va * b.data[k * 3 + c];
    }
    const std::vector<double> sx = Blur(x, w, h, kernel), sy = Blur(y, w, h, kernel), sxx = Blur(xx, w, h, kernel),
                              syy = Blur(yy, w, h, kernel), sxy = Blur(xy, w, h, kernel);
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
