#pragma once
// Image similarity over a validity mask, as lvba eval reports it:
//   PSNR  = 10 log10(255^2 / MSE), MSE over valid pixels and all three channels (8-bit values).
//   SSIM  = mean over valid pixels and channels of the SSIM map with a Gaussian window (11 x 11,
//           sigma 1.5), C1 = (0.01 * 255)^2, C2 = (0.03 * 255)^2. Window statistics use only valid
//           pixels (weights renormalised over the valid part of the window), so holes in a
//           rendering neither count as black nor blur into their neighbours. With every pixel valid
//           and away from the border this is the standard SSIM of Wang et al. 2004.

#include <cstdint>
#include <vector>

#include "image/image.h"

namespace lvba {

// +inf when the images agree exactly on all valid pixels; NaN when no pixel is valid.
double MaskedPsnr(const ImageRgb8& a, const ImageRgb8& b, const std::vector<uint8_t>& valid);
double MaskedSsim(const ImageRgb8& a, const ImageRgb8& b, const std::vector<uint8_t>& valid);

}  // namespace lvba
