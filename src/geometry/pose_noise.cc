#include "geometry/pose_noise.h"

#include <cmath>

#include <Eigen/Geometry>

namespace lvba {

Rigid3d RandomPoseError(std::mt19937* rng, double m, double deg, bool gaussian) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Vector3d axis(n(*rng), n(*rng), n(*rng)), dir(n(*rng), n(*rng), n(*rng));
  const double angle = deg * M_PI / 180.0;
  if (gaussian) {
    const Eigen::Vector3d r = axis * (angle / std::sqrt(3.0)), t = dir * (m / std::sqrt(3.0));
    const double a = r.norm();
    return Rigid3d(a > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(a, r / a)) : Eigen::Quaterniond::Identity(), t);
  }
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized())), m * dir.normalized());
}

}  // namespace lvba
