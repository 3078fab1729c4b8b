#include "lidar/point_cluster.h"

namespace lvba {

PointCluster PointCluster::Transformed(const Rigid3d& b_from_a) const {
  const Eigen::Matrix3d r = b_from_a.rotation.toRotationMatrix();
  const Eigen::Vector3d& t = b_from_a.translation;
  PointCluster out;
  out.n = n;
  const Eigen::Vector3d rs = r * s;
  out.s = rs + n * t;
  out.p = r * p * r.transpose() + rs * t.transpose() + t * rs.transpose() + n * t * t.transpose();
  return out;
}

}  // namespace lvba
