#pragma once
// One LiDAR scan in its sensor frame: points with intensity, as float32 like every LiDAR driver.

#include <vector>

#include <Eigen/Core>

namespace lvba {

struct LidarPoint {
  float x = 0, y = 0, z = 0;
  float intensity = 0;
  Eigen::Vector3d Position() const { return Eigen::Vector3d(x, y, z); }
};

using Scan = std::vector<LidarPoint>;

}  // namespace lvba
