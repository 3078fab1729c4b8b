#pragma once
// How much of a solved common correction the data ask for: the priors' shared correction D, or a
// rigid rig's correction E of one camera (docs/method.md, "Shared correction D"). The test is the
// chi-square of the correction's rotation from identity under its covariance (3 dof); below the
// threshold none of it is kept, above it all or, shrunk, the fraction 1 - threshold / chi-square,
// so two solves whose evidence straddles the threshold do not end a whole correction apart.

#include <Eigen/Core>

#include "geometry/rigid3.h"

namespace lvba {

struct CorrectionEvidence {
  Rigid3d estimated;  // as solved
  // From the final solve; tangent order rotation (rad), then translation (m).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  double chi2 = 0;
  double kept = 1;  // the fraction of `estimated` applied

  bool held() const { return kept == 0; }
  Rigid3d Applied() const;  // the kept fraction of `estimated`: identity when held
};

CorrectionEvidence WeighCorrection(const Rigid3d& estimated, const Eigen::Matrix<double, 6, 6>& covariance,
                                   double min_chi2, bool shrink);

}  // namespace lvba
