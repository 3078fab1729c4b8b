#include "visual/photometric_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace lvba {
namespace {

std::vector<std::vector<double>> Blocks(int count, int size, double sigma, double shared_fraction, int seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<std::vector<double>> blocks(count, std::vector<double>(size));
  const double own = sigma * std::sqrt(1.0 - shared_fraction), shared = sigma * std::sqrt(shared_fraction);
  for (auto& b : blocks) {
    const double common = shared * n(rng);
    for (double& v : b) v = common + own * n(rng);
  }
  return blocks;
}

TEST(PhotometricNoise, IndependentResidualsKeepTheirSpread) {
  const PhotometricNoise noise = NoiseOfResiduals(Blocks(2000, 75, 3.0, 0.0, 1), 2.0);
  EXPECT_NEAR(noise.residual_spread, 3.0, 0.05);
  EXPECT_NEAR(noise.redundancy, 1.0, 0.1);
  EXPECT_NEAR(noise.sigma, 3.0, 0.2);
}

TEST(PhotometricNoise, AnErrorSharedByAPatchCountsOnceNotSeventyFiveTimes) {
  // Half the variance shared by all 75 residuals of a block: sum_k r_k has variance
  // 75 * 0.5 + 75^2 * 0.5 times sigma^2, so the redundancy is 0.5 + 75 * 0.5 = 38.
  const PhotometricNoise half = NoiseOfResiduals(Blocks(4000, 75, 3.0, 0.5, 2), 2.0);
  EXPECT_NEAR(half.redundancy, 38.0, 3.0);
  EXPECT_NEAR(half.sigma, half.residual_spread * std::sqrt(half.redundancy), 1e-9);
  const PhotometricNoise all = NoiseOfResiduals(Blocks(4000, 75, 3.0, 1.0, 3), 2.0);
  EXPECT_NEAR(all.redundancy, 75.0, 1e-6);
}

TEST(PhotometricNoise, PixelsOutsideTheTargetAndEmptyInputAreNotMeasured) {
  std::vector<std::vector<double>> blocks = Blocks(2000, 75, 3.0, 0.0, 4);
  for (auto& b : blocks) std::fill(b.begin(), b.begin() + 30, 0.0);  // exact zeros: outside
  EXPECT_NEAR(NoiseOfResiduals(blocks, 2.0).residual_spread, 3.0, 0.06);
  const PhotometricNoise none = NoiseOfResiduals({}, 2.0);
  EXPECT_EQ(none.sigma, 2.0);
  EXPECT_EQ(none.redundancy, 1.0);
}

}  // namespace
}  // namespace lvba
