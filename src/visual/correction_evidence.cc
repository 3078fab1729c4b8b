#include "visual/correction_evidence.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace lvba {

Rigid3d CorrectionEvidence::Applied() const {
  if (held()) return Rigid3d();
  return kept == 1 ? estimated : InterpolateRigid3d(Rigid3d(), estimated, kept);
}

CorrectionEvidence WeighCorrection(const Rigid3d& estimated, const Eigen::Matrix<double, 6, 6>& covariance,
                                   double min_chi2, bool shrink) {
  CorrectionEvidence e;
  e.estimated = estimated;
  e.covariance = covariance;
  const Eigen::AngleAxisd d(estimated.rotation);
  const Eigen::Vector3d phi = d.angle() * d.axis();
  e.chi2 = phi.dot(covariance.topLeftCorner<3, 3>().ldlt().solve(phi));
  if (e.chi2 < min_chi2) {
    e.kept = 0;
  } else {
    e.kept = shrink && e.chi2 > 0 ? 1.0 - min_chi2 / e.chi2 : 1.0;
  }
  return e;
}

}  // namespace lvba
