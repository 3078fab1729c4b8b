#pragma once
// The two-view geometry COLMAP would estimate for a pair whose poses are known: calibrated
// configuration, relative pose (unit-length translation, as COLMAP stores it), E = [t]x R and
// F = K2^-T E K1^-1 (distortion ignored, as in COLMAP's own known-pose pipeline).

#include "colmap_io/database.h"

namespace lvba {

TwoViewGeometry CalibratedTwoViewGeometry(const Camera& camera1, const Rigid3d& cam1_from_world, const Camera& camera2,
                                          const Rigid3d& cam2_from_world, const FeatureMatches& inlier_matches);

}  // namespace lvba
