#include "image/undistort.h"
#include "util/parallel_for.h"

#include <algorithm>
#include <cmath>

namespace lvba {

Camera PinholeOf(const Camera& distorted) {
  Camera pinhole = distorted;
  pinhole.model_id = CameraModelId::kPinhole;
  const Eigen::Matrix3d k = distorted.CalibrationMatrix();
  pinhole.params = {k(0, 0), k(1, 1), k(0, 2), k(1, 2)};
  return pinhole;
}

ImageRgb8 UndistortImage(const ImageRgb8& image, const Camera& distorted, const Camera& pinhole) {
  ImageRgb8 out(static_cast<int>(pinhole.width), static_cast<int>(pinhole.height));
  std::fill(out.data.begin(), out.data.end(), 0);
  ParallelFor(out.height, [&](int y) {
    for (int x = 0; x < out.width; ++x) {
      const Eigen::Vector3d ray = pinhole.CamFromImg(Eigen::Vector2d(x + 0.5, y + 0.5));
      const Eigen::Vector2d source = distorted.ImgFromCam(ray);
      Eigen::Vector3f rgb;
      if (!SampleBilinear(image, source.x(), source.y(), &rgb)) continue;
      uint8_t* px = out.At(x, y);
      for (int c = 0; c < 3; ++c) px[c] = ToByte(rgb[c]);
    }
  }, 8);
  return out;
}

}  // namespace lvba
