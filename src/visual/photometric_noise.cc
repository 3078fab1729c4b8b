#include "visual/photometric_noise.h"
#include "util/parallel_for.h"

#include <algorithm>
#include <cmath>

namespace lvba {

PhotometricNoise NoiseOfResiduals(const std::vector<std::vector<double>>& blocks, double fallback_sigma) {
  std::vector<float> magnitudes;
  double sum_squared = 0, squared_sum = 0;
  for (const std::vector<double>& r : blocks) {
    double sum = 0;
    for (double v : r) {
      if (v == 0.0) continue;
      magnitudes.push_back(static_cast<float>(std::abs(v)));
      sum += v;
      sum_squared += v * v;
    }
    squared_sum += sum * sum;
  }
  PhotometricNoise noise;
  noise.sigma = noise.residual_spread = fallback_sigma;
  if (magnitudes.empty() || !(sum_squared > 0)) return noise;
  std::nth_element(magnitudes.begin(), magnitudes.begin() + magnitudes.size() / 2, magnitudes.end());
  const double spread = 1.4826 * magnitudes[magnitudes.size() / 2];
  if (!(spread > 0)) return noise;
  noise.residual_spread = spread;
  noise.redundancy = std::max(1.0, squared_sum / sum_squared);
  noise.sigma = spread * std::sqrt(noise.redundancy);
  return noise;
}

PhotometricNoise EstimatePhotometricNoise(const std::vector<const PhotometricCost*>& costs,
                                          const std::vector<std::vector<const double*>>& parameters,
                                          double fallback_sigma) {
  const long n = static_cast<long>(costs.size());
  std::vector<std::vector<double>> residuals(n);
  ParallelFor(n, [&](long b) {
    residuals[b].resize(costs[b]->num_residuals());
    // A block outside the exposure range has no residuals to measure.
    if (!costs[b]->Evaluate(parameters[b].data(), residuals[b].data(), nullptr)) residuals[b].clear();
  }, 256);
  return NoiseOfResiduals(residuals, fallback_sigma);
}

}  // namespace lvba
