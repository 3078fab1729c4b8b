#include "image/image.h"

#include <cmath>

namespace lvba {

bool SampleBilinear(const ImageRgb8& image, double x, double y, Eigen::Vector3f* rgb) {
  if (image.width < 2 || image.height < 2) return false;
  const double u = x - 0.5, v = y - 0.5;
  if (!(u >= 0) || !(v >= 0) || u > image.width - 1 || v > image.height - 1) return false;
  const int x0 = std::min(static_cast<int>(u), image.width - 2), y0 = std::min(static_cast<int>(v), image.height - 2);
  const float ax = static_cast<float>(u - x0), ay = static_cast<float>(v - y0);
  const uint8_t* a = image.At(x0, y0);
  const uint8_t* b = image.At(x0 + 1, y0);
  const uint8_t* c = image.At(x0, y0 + 1);
  const uint8_t* d = image.At(x0 + 1, y0 + 1);
  for (int k = 0; k < 3; ++k) {
    (*rgb)[k] = (1 - ay) * ((1 - ax) * a[k] + ax * b[k]) + ay * ((1 - ax) * c[k] + ax * d[k]);
  }
  return true;
}

}  // namespace lvba
