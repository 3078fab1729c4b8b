#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "evaluation/image_metrics.h"

namespace lvba {
namespace {

ImageRgb8 RandomImage(int w, int h, uint32_t seed) {
  ImageRgb8 image(w, h);
  std::mt19937 rng(seed);
  for (uint8_t& v : image.data) v = static_cast<uint8_t>(rng() % 256);
  return image;
}

TEST(ImageMetrics, PsnrByHand) {
  ImageRgb8 a(8, 6), b(8, 6);
  for (size_t i = 0; i < a.data.size(); ++i) a.data[i] = 100, b.data[i] = 105;
  std::vector<uint8_t> valid(48, 1);
  // MSE = 25 on every channel: PSNR = 10 log10(255^2 / 25).
  EXPECT_NEAR(MaskedPsnr(a, b, valid), 10 * std::log10(65025.0 / 25.0), 1e-12);
  // Invalid pixels do not count, however wrong they are.
  b.data[0] = b.data[1] = b.data[2] = 255;
  valid[0] = 0;
  EXPECT_NEAR(MaskedPsnr(a, b, valid), 10 * std::log10(65025.0 / 25.0), 1e-12);
  EXPECT_TRUE(std::isinf(MaskedPsnr(a, a, valid)));
  EXPECT_TRUE(std::isnan(MaskedPsnr(a, b, std::vector<uint8_t>(48, 0))));
}

// Direct evaluation of the documented formula: for each valid pixel, Gaussian weights over the
// valid pixels of its 11 x 11 window, renormalised; means, variances, covariance; SSIM.
double NaiveMaskedSsim(const ImageRgb8& a, const ImageRgb8& b, const std::vector<uint8_t>& valid) {
  const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);
  double total = 0;
  size_t n = 0;
  for (int c = 0; c < 3; ++c) {
    for (int y = 0; y < a.height; ++y) {
      for (int x = 0; x < a.width; ++x) {
        if (!valid[size_t(y) * a.width + x]) continue;
        double w = 0, mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0;
        for (int dy = -5; dy <= 5; ++dy)
          for (int dx = -5; dx <= 5; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= a.width || yy >= a.height || !valid[size_t(yy) * a.width + xx]) continue;
            const double g = std::exp(-(dx * dx) / 4.5) * std::exp(-(dy * dy) / 4.5);
            const double va = a.At(xx, yy)[c], vb = b.At(xx, yy)[c];
            w += g, mx += g * va, my += g * vb, sxx += g * va * va, syy += g * vb * vb, sxy += g * va * vb;
          }
        mx /= w, my /= w;
        const double vx = sxx / w - mx * mx, vy = syy / w - my * my, cov = sxy / w - mx * my;
        total += ((2 * mx * my + c1) * (2 * cov + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
        ++n;
      }
    }
  }
  return total / n;
}

TEST(ImageMetrics, SsimMatchesTheFormulaEvaluatedDirectly) {
  const ImageRgb8 a = RandomImage(23, 17, 1);
  ImageRgb8 b = a;
  std::mt19937 rng(2);
  for (uint8_t& v : b.data) v = static_cast<uint8_t>(std::clamp(int(v) + int(rng() % 41) - 20, 0, 255));
  std::vector<uint8_t> valid(23 * 17, 1);
  for (size_t k = 0; k < valid.size(); k += 7) valid[k] = 0;  // holes, as in a sparse rendering
  // The filter runs in single precision (measured 2e-8 off the double-precision formula); runs
  // report SSIM to four decimals.
  EXPECT_NEAR(MaskedSsim(a, b, valid), NaiveMaskedSsim(a, b, valid), 1e-6);
  std::vector<uint8_t> all(23 * 17, 1);
  EXPECT_NEAR(MaskedSsim(a, b, all), NaiveMaskedSsim(a, b, all), 1e-6);
}

TEST(ImageMetrics, SsimIsOneForIdenticalAndFallsWithNoise) {
  const ImageRgb8 a = RandomImage(40, 30, 3);
  std::vector<uint8_t> valid(1200, 1);
  EXPECT_NEAR(MaskedSsim(a, a, valid), 1.0, 1e-12);
  double previous = 1.0;
  for (int amplitude : {5, 20, 60}) {
    ImageRgb8 b = a;
    std::mt19937 rng(4);
    for (uint8_t& v : b.data) v = static_cast<uint8_t>(std::clamp(int(v) + int(rng() % (2 * amplitude + 1)) - amplitude, 0, 255));
    const double s = MaskedSsim(a, b, valid);
    EXPECT_LT(s, previous) << amplitude;
    previous = s;
  }
}

}  // namespace
}  // namespace lvba
