#include "colmap_io/two_view_geometry.h"

namespace lvba {

TwoViewGeometry CalibratedTwoViewGeometry(const Camera& camera1, const Rigid3d& cam1_from_world, const Camera& camera2,
                                          const Rigid3d& cam2_from_world, const FeatureMatches& inlier_matches) {
  TwoViewGeometry geometry;
  geometry.config = TwoViewConfig::kCalibrated;
  const Rigid3d cam2_from_cam1 = cam2_from_world * cam1_from_world.Inverse();
  geometry.qvec = cam2_from_cam1.rotation;
  const double baseline = cam2_from_cam1.translation.norm();
  geometry.tvec = baseline > 0 ? Eigen::Vector3d(cam2_from_cam1.translation / baseline) : Eigen::Vector3d::Zero();
  geometry.E = SkewSymmetric(geometry.tvec) * cam2_from_cam1.rotation.toRotationMatrix();
  geometry.F = camera2.CalibrationMatrix().inverse().transpose() * geometry.E * camera1.CalibrationMatrix().inverse();
  geometry.inlier_matches = inlier_matches;
  return geometry;
}

}  // namespace lvba
