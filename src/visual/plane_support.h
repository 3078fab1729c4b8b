#pragma once
// Does the LiDAR map hold a patch's plane under a given spot? A scene point's patch is warped as
// if it were all on one plane; where part of it shows sky, another surface round a corner or the
// background beside an object, the warp is wrong in a way that biases every pose it touches (DoG
// picks exactly such outlines). The z-buffer test in scene_points.cc catches nearer surfaces;
// this catches *missing* ones: a spot is supported when a plane point with a matching normal lies
// within `radius` of it and within `tolerance` of the plane.

#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "geometry/voxel_key.h"
#include "lidar/plane_points.h"

namespace lvba {

class PlaneSupport {
 public:
  PlaneSupport(const std::vector<PlanePoint>& points, double radius, double tolerance = 0.03);
  // `spot` on the plane through `plane_point` with unit `normal`.
  bool Supports(const Eigen::Vector3d& spot, const Eigen::Vector3d& plane_point, const Eigen::Vector3d& normal) const;

 private:
  const std::vector<PlanePoint>* points_;
  double radius_, tolerance_;
  std::unordered_map<VoxelKey, std::vector<uint32_t>, VoxelKeyHash> cells_;
};

}  // namespace lvba
