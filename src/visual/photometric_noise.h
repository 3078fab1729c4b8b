#pragma once
// The standard deviation the photometric residuals are divided by, measured from the residuals
// themselves. Two things make a fixed image-noise figure wrong on real images:
//   - the residuals are mostly model error (sub-pixel misalignment, blur, vignetting, surfaces
//     that are not quite the LiDAR plane), several times the sensor noise;
//   - the 3 N^2 residuals of one patch are far from independent (the colour channels move
//     together, neighbouring pixels share the blur), so counting each as one measurement makes a
//     patch weigh as much as dozens of independent ones against the pose priors.
// Measured: sigma = s * sqrt(c), with s the robust per-residual spread (1.4826 x median |r|) and
// c = sum_b (sum_k r_bk)^2 / sum_b sum_k r_bk^2 the redundancy of a block's residuals (1 when
// they are independent, their count when they are one error repeated).

#include <vector>

#include "visual/photometric_cost.h"

namespace lvba {

struct PhotometricNoise {
  double residual_spread = 0;  // s, 8-bit levels
  double redundancy = 1;       // c, >= 1
  double sigma = 0;            // s * sqrt(c)
};

// From residual blocks given directly (8-bit levels; exact zeros are pixels outside the target
// and are skipped).
PhotometricNoise NoiseOfResiduals(const std::vector<std::vector<double>>& blocks, double fallback_sigma);

// `costs` built with sigma 1; `parameters[b]` the four parameter blocks of costs[b]. Deterministic
// for any thread count. Falls back to `fallback_sigma` when no residual is non-zero.
PhotometricNoise EstimatePhotometricNoise(const std::vector<const PhotometricCost*>& costs,
                                          const std::vector<std::vector<const double*>>& parameters,
                                          double fallback_sigma);

}  // namespace lvba
