#include "scene/camera.h"

#include <algorithm>

#include <cmath>

namespace lvba {

std::string Camera::Validate() const {
  if (!IsKnownCameraModelId(static_cast<int>(model_id))) {
    return "unknown camera model id " + std::to_string(static_cast<int>(model_id));
  }
  const int expected = CameraModelNumParams(model_id);
  if (static_cast<int>(params.size()) != expected) {
    return CameraModelName(model_id) + " takes " + std::to_string(expected) + " parameters (" +
           CameraModelParamsInfo(model_id) + "), got " + std::to_string(params.size());
  }
  if (width == 0 || height == 0) return "width and height must be positive";
  for (double p : params) {
    if (!std::isfinite(p)) return "camera parameters must be finite";
  }
  const OpenCVParams c = ToOpenCVParams(model_id, params);
  if (c.fx <= 0 || c.fy <= 0) return "focal lengths must be positive";
  return "";
}

Eigen::Matrix3d Camera::CalibrationMatrix() const {
  const OpenCVParams c = ToOpenCVParams(model_id, params);
  Eigen::Matrix3d k;
  k << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  return k;
}

bool IsPinhole(const Camera& camera) {
  return camera.model_id == CameraModelId::kPinhole || camera.model_id == CameraModelId::kSimplePinhole;
}

bool HasDistortion(const Camera& camera) {
  if (IsPinhole(camera)) return false;
  const size_t first = camera.model_id == CameraModelId::kOpenCV ? 4 : 3;  // after f(x, y), cx, cy
  return std::any_of(camera.params.begin() + std::min(first, camera.params.size()), camera.params.end(),
                     [](double p) { return p != 0.0; });
}

}  // namespace lvba
