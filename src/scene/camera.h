#pragma once
// One intrinsic calibration, as a COLMAP camera (cameras.txt/.bin, the database's cameras table).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "camera/camera_model.h"
#include "scene/types.h"

namespace lvba {

struct Camera {
  camera_t camera_id = 0;
  CameraModelId model_id = CameraModelId::kInvalid;
  uint64_t width = 0;
  uint64_t height = 0;
  std::vector<double> params;
  // The database's prior_focal_length flag: true when the focal length is known, not guessed.
  bool has_prior_focal_length = true;

  // Empty when valid, else what is wrong (model id, parameter count, size, finite values).
  std::string Validate() const;

  Eigen::Vector2d ImgFromCam(const Eigen::Vector3d& point_in_cam,
                             Eigen::Matrix<double, 2, 3>* jacobian = nullptr) const {
    return CameraModelImgFromCam(model_id, params, point_in_cam, jacobian);
  }
  Eigen::Vector3d CamFromImg(const Eigen::Vector2d& pixel) const {
    return CameraModelCamFromImg(model_id, params, pixel);
  }
  // Pinhole K (fx, fy, cx, cy), ignoring distortion.
  Eigen::Matrix3d CalibrationMatrix() const;
  bool IsInside(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= 0 && pixel.y() >= 0 && pixel.x() < width && pixel.y() < height;
  }
};

// PINHOLE or SIMPLE_PINHOLE: the models 3DGS and most trainers accept.
bool IsPinhole(const Camera& camera);
// Another model with a non-zero distortion parameter (an OPENCV camera with k = p = 0 has none).
bool HasDistortion(const Camera& camera);

}  // namespace lvba
