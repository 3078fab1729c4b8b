#pragma once
// COLMAP's camera models, with COLMAP's ids, names and parameter order:
//   SIMPLE_PINHOLE (0): f, cx, cy              PINHOLE (1): fx, fy, cx, cy
//   SIMPLE_RADIAL  (2): f, cx, cy, k           RADIAL  (3): f, cx, cy, k1, k2
//   OPENCV         (4): fx, fy, cx, cy, k1, k2, p1, p2
// Pixel convention is COLMAP's: the centre of the top-left pixel is (0.5, 0.5).
// All five are OPENCV with some terms zero, so one projection function serves them all.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace lvba {

enum class CameraModelId : int {
  kInvalid = -1,
  kSimplePinhole = 0,
  kPinhole = 1,
  kSimpleRadial = 2,
  kRadial = 3,
  kOpenCV = 4,
};

bool IsKnownCameraModelId(int id);
// "PINHOLE" etc.; "UNKNOWN" for kInvalid.
std::string CameraModelName(CameraModelId model);
// kInvalid for an unknown name.
CameraModelId CameraModelFromName(const std::string& name);
// Number of parameters of a model (0 for kInvalid).
int CameraModelNumParams(CameraModelId model);
// "f, cx, cy" etc., for error messages and documentation.
std::string CameraModelParamsInfo(CameraModelId model);

// The parameters of any model, expanded to OPENCV's (fx, fy, cx, cy, k1, k2, p1, p2).
struct OpenCVParams {
  double fx, fy, cx, cy, k1 = 0, k2 = 0, p1 = 0, p2 = 0;
};
OpenCVParams ToOpenCVParams(CameraModelId model, const std::vector<double>& params);

// Pixel of a point in the camera frame (z > 0 expected; callers check cheirality). When
// `jacobian` is given it receives d(pixel)/d(point_in_cam), 2x3.
Eigen::Vector2d CameraModelImgFromCam(CameraModelId model, const std::vector<double>& params,
                                      const Eigen::Vector3d& point_in_cam,
                                      Eigen::Matrix<double, 2, 3>* jacobian = nullptr);

// Ray (x, y, 1) in the camera frame through a pixel; distortion is inverted by Newton steps.
Eigen::Vector3d CameraModelCamFromImg(CameraModelId model, const std::vector<double>& params,
                                      const Eigen::Vector2d& pixel);

}  // namespace lvba
