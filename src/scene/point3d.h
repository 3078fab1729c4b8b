#pragma once
// One 3D point with its track, as a COLMAP points3D record, plus our surface normal.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "scene/types.h"

namespace lvba {

struct TrackElement {
  image_t image_id = 0;
  point2D_t point2D_idx = 0;
  bool operator==(const TrackElement& o) const {
    return image_id == o.image_id && point2D_idx == o.point2D_idx;
  }
};

struct Point3D {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Matrix<uint8_t, 3, 1> color = Eigen::Matrix<uint8_t, 3, 1>::Zero();
  // Mean reprojection error in pixels; COLMAP writes -1 when unknown.
  double error = -1.0;
  std::vector<TrackElement> track;
  // Plane normal from the LiDAR map (scene points are plane points). COLMAP files have no normals:
  // they go to the side file points3D_normals.txt.
  std::optional<Eigen::Vector3d> normal;
};

}  // namespace lvba
