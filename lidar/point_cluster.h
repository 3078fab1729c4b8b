#pragma once
// BALM2's point cluster: the sufficient statistics of a point set (count, sum, sum of outer
// products). A rigid transform maps a cluster in closed form, so cost and derivatives of a voxel
// never touch its raw points.

#include <Eigen/Core>

#include "geometry/rigid3.h"

namespace lvba {

struct PointCluster {
  double n = 0;
  Eigen::Vector3d s = Eigen::Vector3d::Zero();  // sum of points
  Eigen::Matrix3d p = Eigen::Matrix3d::Zero();  // sum of outer products

  void Add(const Eigen::Vector3d& x) {
    n += 1;
    s += x;
    p += x * x.transpose();
  }
  PointCluster& operator+=(const PointCluster& o) {
    n += o.n, s += o.s, p += o.p;
    return *this;
  }
  // The cluster of the transformed points y = R x + t:
  //   S' = R S + n t,  P' = R P R^T + R S t^T + t (R S)^T + n t t^T.
  PointCluster Transformed(const Rigid3d& b_from_a) const;
  Eigen::Vector3d Mean() const { return s / n; }
  Eigen::Matrix3d Covariance() const { return p / n - Mean() * Mean().transpose(); }
};

}  // namespace lvba
