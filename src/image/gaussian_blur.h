#pragma once
// Separable Gaussian blur of an interleaved float image (borders clamped), radius 3 sigma.

#include <vector>

namespace lvba {

void GaussianBlurInPlace(std::vector<float>* data, int width, int height, int channels, double sigma);

}  // namespace lvba
