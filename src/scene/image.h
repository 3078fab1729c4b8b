#pragma once
// One registered image, as a COLMAP image record, plus our relative exposure time.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "scene/types.h"

namespace lvba {

struct Point2D {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  point3D_t point3D_id = kInvalidPoint3DId;
  bool HasPoint3D() const { return point3D_id != kInvalidPoint3DId; }
};

struct Image {
  image_t image_id = 0;
  std::string name;
  camera_t camera_id = 0;
  Rigid3d cam_from_world;
  // Every keypoint of the image in the database's keypoint order (so a point2D index is the
  // keypoint row), observed or not.
  std::vector<Point2D> points2D;
  // Relative exposure time eps (paper, Appendix A eq. 7): tau_i / tau_first. Not part of COLMAP's
  // files; stored in the side file exposures.txt.
  double exposure = 1.0;

  Eigen::Vector3d ProjectionCenter() const { return cam_from_world.OriginInSource(); }
  size_t NumObservations() const;
};

}  // namespace lvba
